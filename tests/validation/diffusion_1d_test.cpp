// Validation: a finite box of pollutant diffusing in still water against the erf solution.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "record.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/verify/advection_diffusion_1d.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace {

using namespace sphflood;

// 1-D still water, depth 1 m, walls at 0 and 4000 m, C = 1 on [1750, 2250] m, particles dx.
double run_box(double D, double dx, double t_end, double* mass_error, double* min_c) {
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<1>(1.2);
  for (double x = 0.5 * dx; x < 4000.0; x += dx)
    f.add(x, 0.0, kWaterDensity * dx / s, kWaterDensity, 1.2 * dx, x >= 1750.0 && x <= 2250.0 ? 1.0 : 0.0);
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.walls.x_min = 0.0;
  config.walls.x_max = 4000.0;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config);
  const double m0 = sim.pollutant_mass();
  sim.advance(t_end);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  *mass_error = std::abs(sim.pollutant_mass() - m0) / m0;
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  *min_c = 1.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(verify::BoxSource1D{1750.0, 2250.0, 1.0, 0.0, D}.concentration(p.x[i], t_end));
    *min_c = std::min(*min_c, p.conc[i]);
  }
  const double e1 = verify::error_norms(num, ex).e1;
  std::printf("box diffusion D %g, dx %g, t %g s: E1(C) %.5f, mass error %.1e, min C %.2e, %zu particles, %ld steps (%d sub-steps), %.1f s\n",
              D, dx, t_end, e1, *mass_error, *min_c, sim.fluid_count(), sim.steps(),
              sim.last_diffusion_stats().substeps, wall);
  validation::record("1-D box in still water, D " + validation::fmt("%g", D) + " m2/s, t 1300 s", 1, dx,
                     sim.fluid_count(), sim.steps(), wall,
                     "E1(C) " + validation::fmt("%.2e", e1) + ", mass error " +
                         validation::fmt("%.1e", *mass_error) + ", min C " + validation::fmt("%.1e", *min_c),
                     "E1(C) <= 0.01, mass 1e-10, C >= 0");
  return e1;
}

TEST(BoxDiffusion, StillWaterMatchesErfSolution) {
  for (double D : {5.0, 50.0}) {
    double mass_error = 0.0, min_c = 0.0;
    const double e1 = run_box(D, 2.0, 1300.0, &mass_error, &min_c);
    EXPECT_LE(e1, 0.01) << "D = " << D;  // the seed paper's target for its D = 5, 50 cases
    EXPECT_LE(mass_error, 1e-10);
    EXPECT_GE(min_c, 0.0);
  }
}

}  // namespace
