// Manning friction stays stable and physical on a 1 mm sheet flow over a rough slope.
#include <gtest/gtest.h>

#include <cmath>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/terrain/bed_line.hpp"
#include "support/particle_sets.hpp"

namespace {

using namespace sphflood;

TEST(Friction, MillimetreSheetReachesManningVelocityWithoutReversal) {
  // Slope S = 0.01 down towards +x, n = 0.1, depth 1 mm: Manning's uniform velocity is
  // u = d^(2/3) S^(1/2) / n = 0.01 m/s, reached within t ~ u / (g S) = 0.1 s.
  const double dx = 0.1, slope = 0.01, depth = 0.001, n = 0.1;
  std::vector<double> b;
  for (double x = 0.5 * dx; x < 20.0; x += dx) b.push_back(-slope * x);
  const terrain::BedLine line(0.5 * dx, dx, b, {n});
  particles::FluidParticles f =
      sphflood::testing::line_lattice({.dx = dx, .x_hi = 20.0, .depth = [&](double, double) { return depth; }});
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.x_lo = 0.0;
  config.x_hi = 20.0;
  integrate::Simulation sim(std::move(f), config, nullptr, &line);
  sim.advance(5.0);
  const auto& p = sim.particles();
  int checked = 0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    ASSERT_TRUE(std::isfinite(p.u[i]));
    EXPECT_GE(p.u_full[i], 0.0) << "friction reversed the flow at x = " << p.x[i];
    if (p.x[i] > 5.0 && p.x[i] < 15.0) {  // away from the upstream edge and the outflow
      // The sheet drains (nothing flows in at x = 0), so compare with Manning's velocity for
      // the particle's own depth; the surface slope stays within a few % of the bed slope.
      const double local = std::pow(p.depth[i], 2.0 / 3.0) * std::sqrt(slope) / n;
      EXPECT_NEAR(p.u_full[i], local, 0.1 * local) << "x = " << p.x[i] << ", d = " << p.depth[i];
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

}  // namespace
