// Removed particles stay removed: the ghost rows are stripped, never the set regrown.
#include <gtest/gtest.h>

#include <cmath>

#include "sphflood/integrate/simulation.hpp"
#include "support/particle_sets.hpp"

namespace {

using namespace sphflood;

// Uniform 1-D flow (u = 2 m/s, depth 1 m) into an outflow at x = 20 m. Before the fix,
// strip_ghosts resized the set back to the previous fluid count after a removal, appending
// zero rows (h = 0) that stopped the run in the neighbour grid.
TEST(Removal, OutflowRemovesParticlesAndTheRunContinues) {
  particles::FluidParticles f = sphflood::testing::line_lattice({.dx = 0.2, .x_hi = 20.0, .u = 2.0});
  const std::size_t n0 = f.size();
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.x_lo = 0.0;
  config.x_hi = 20.0;
  integrate::Simulation sim(std::move(f), config);
  const double mass0 = sim.water_mass();
  ASSERT_NO_THROW(sim.advance(2.0));
  const auto removed = sim.removals().count();
  EXPECT_GT(removed, 10u);  // ~4 m of the sheet have flowed out
  EXPECT_EQ(sim.fluid_count() + removed, n0);
  EXPECT_NEAR(sim.water_mass() + sim.removals().mass, mass0, 1e-12 * mass0);
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    EXPECT_GT(sim.particles().mass[i], 0.0) << i;
    EXPECT_LE(sim.particles().x[i], 20.0) << i;
  }
}

}  // namespace
