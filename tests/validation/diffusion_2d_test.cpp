// Validation: a uniform disc of pollutant diffusing in still water (2-D) against the exact
// convolution solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "record.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/verify/disc_source_2d.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace {

using namespace sphflood;

TEST(DiscDiffusion, StillWaterMatchesExactSolution) {
  // 100 x 100 m pond, depth 1 m, walls; C = 1 inside r < 15 m of (50, 50); D = 1 m^2/s; t = 50 s
  // (spread sqrt(4 D t) = 14 m, so the walls stay clean); particles at 1 m.
  const double dx = 1.0, D = 1.0, t_end = 50.0, s = kernels::lattice_sum<2>(1.2);
  particles::FluidParticles f;
  for (double x = 0.5; x < 100.0; x += dx)
    for (double y = 0.5; y < 100.0; y += dx)
      f.add(x, y, kWaterDensity * dx * dx / s, kWaterDensity, 1.2 * dx,
            std::hypot(x - 50.0, y - 50.0) < 15.0 ? 1.0 : 0.0);
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = config.walls.y_max = 100.0;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config);
  const double m0 = sim.pollutant_mass();
  sim.advance(t_end);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  verify::DiscSource2D exact;
  exact.radius = 15.0;
  exact.centre = Vec2(50.0, 50.0);
  exact.velocity = Vec2(0.0, 0.0);
  exact.d_long = exact.d_trans = D;
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  double min_c = 1.0, max_c = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(exact.concentration(p.x[i], p.y[i], t_end));
    min_c = std::min(min_c, p.conc[i]);
    max_c = std::max(max_c, p.conc[i]);
  }
  const double e1 = verify::error_norms(num, ex).e1;
  const double mass_error = std::abs(sim.pollutant_mass() - m0) / m0;
  std::printf("disc diffusion 2-D, D 1, t 50 s: E1(C) %.5f, max C %.4f (exact %.4f), min C %.1e, mass error %.1e, %zu particles, %ld steps, %.1f s\n",
              e1, max_c, exact.concentration(50.0, 50.0, t_end), min_c, mass_error, sim.fluid_count(),
              sim.steps(), wall);
  validation::record("2-D disc in still water, D 1 m2/s, t 50 s", 2, dx, sim.fluid_count(), sim.steps(),
                     wall,
                     "E1(C) " + validation::fmt("%.5f", e1) + ", mass error " + validation::fmt("%.1e", mass_error) +
                         ", min C " + validation::fmt("%.1e", min_c),
                     "E1(C) <= 0.02, mass 1e-10, 0 <= C <= 1");
  // The lattice disc's area differs from pi R^2 by the staircase of its rim; 0.02 leaves room
  // above the measured 0.0145 (peak 0.6866 against 0.6753: the operator diffuses ~3 % too slowly
  // at h = 1.2 dx) for the rim staircase and platform rounding.
  EXPECT_LE(e1, 0.02);
  EXPECT_LE(mass_error, 1e-10);
  EXPECT_GE(min_c, 0.0);
  EXPECT_LE(max_c, 1.0);
}

}  // namespace
