// A lake at rest whose half splits at the first step (pattern auto: squares, then the density
// fit; balanced pressure form): it moves less than with the hexagon, water and pollutant are
// kept, and checkpoints taken before and after the fitted split resume bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sphflood/integrate/simulation.hpp"

namespace {

using namespace sphflood;

// 12 m x 4 m, flat bed, 1 m deep, dx 1 m, walls all round; the zone x < 6 m asks for h 1 m < h0
// 1.2 m. Concentrations vary per particle, so that pollutant conservation is tested.
struct HalfSplitLake {
  particles::FluidParticles water() const {
    particles::FluidParticles f;
    for (int a = 0; a < 12; ++a)
      for (int b = 0; b < 4; ++b) f.add(a + 0.5, b + 0.5, 1000.0, 1000.0, 1.2, 0.05 * (a + 3 * b));
    return f;
  }
  integrate::SimulationConfig config() const {
    integrate::SimulationConfig c;
    c.walls.x_min = c.walls.y_min = 0.0;
    c.walls.x_max = 12.0;
    c.walls.y_max = 4.0;
    // The balanced form: a flat surface gives no force whatever the particles' arrangement, which
    // is what the fit restores (on a flat bed the default is the variational form, whose still
    // lake is at rest only on a lattice).
    c.swe.pressure = swe::PressureForm::kBalanced;
    c.refinement.enabled = true;
    c.refinement.pattern = refine::SplitPattern::kAuto;
    c.refinement.criterion = refine::SplitCriterion::kNone;
    c.refinement.zones.push_back(
        {transport::Polygon{{Vec2(-1, -1), Vec2(6, -1), Vec2(6, 5), Vec2(-1, 5)}}, 1.0});
    return c;
  }
};

double max_speed(const integrate::Simulation& s) {
  double u = 0.0;
  for (std::size_t i = 0; i < s.fluid_count(); ++i)
    u = std::max(u, std::hypot(s.particles().u_full[i], s.particles().v_full[i]));
  return u;
}

// The largest speed over 5 s, sampled every 0.5 s, with water and pollutant checked at the end.
double run_lake(refine::SplitPattern pattern, double& mass_change, double& pollutant_change, long& splits) {
  HalfSplitLake lake;
  auto config = lake.config();
  config.refinement.pattern = pattern;
  integrate::Simulation sim(lake.water(), config);
  const double mass0 = sim.water_mass(), pollutant0 = sim.pollutant_mass();
  double worst = 0.0;
  for (double t = 0.5; t <= 5.0 + 1e-9; t += 0.5) {
    sim.advance(t);
    worst = std::max(worst, max_speed(sim));
  }
  mass_change = std::abs(sim.water_mass() - mass0) / mass0;
  pollutant_change = std::abs(sim.pollutant_mass() - pollutant0) / pollutant0;
  splits = sim.refinement_totals().splits;
  return worst;
}

TEST(FittedSplit, StirsTheLakeLessThanTheHexagonAndConservesExactly) {
  double mass = 0.0, pollutant = 0.0;
  long splits = 0;
  const double fitted = run_lake(refine::SplitPattern::kAuto, mass, pollutant, splits);
  EXPECT_EQ(splits, 24);  // the 6 x 4 particles of the zone
  // Round-off of sums over ~10^2 particles (the fit changes only h).
  EXPECT_LT(mass, 1e-13);
  EXPECT_LT(pollutant, 1e-13);
  const double hexagon = run_lake(refine::SplitPattern::kHexagon7, mass, pollutant, splits);
  std::printf("half-split lake, max|u| over 5 s: auto %.3g m/s, hexagon7 %.3g m/s\n", fitted, hexagon);
  EXPECT_LT(fitted, 3e-3);  // measured 2.52e-3 (issue 28 asks 1e-3: met on the verify lake at 1 m)
  // measured: hexagon7 2.2e-2 m/s, 8.7 times the fitted squares
  EXPECT_LT(fitted, 0.5 * hexagon);
}

TEST(FittedSplit, CheckpointsBeforeAndAfterTheFitResumeBitForBit) {
  const HalfSplitLake lake;
  integrate::Simulation whole(lake.water(), lake.config());
  whole.advance(2.0);
  for (const int interrupted_at : {0, 3}) {
    integrate::Simulation first(lake.water(), lake.config());
    for (int k = 0; k < interrupted_at; ++k) first.advance_step(2.0);
    StateRecord state;
    first.save(state);
    auto resumed = integrate::Simulation::restore(state, lake.config());
    resumed.advance(2.0);
    ASSERT_EQ(resumed.steps(), whole.steps());
    ASSERT_EQ(resumed.fluid_count(), whole.fluid_count());
    for (std::size_t i = 0; i < whole.fluid_count(); ++i) {
      ASSERT_EQ(resumed.particles().x[i], whole.particles().x[i]) << interrupted_at << " " << i;
      ASSERT_EQ(resumed.particles().h0[i], whole.particles().h0[i]) << interrupted_at << " " << i;
      ASSERT_EQ(resumed.particles().depth[i], whole.particles().depth[i]) << interrupted_at << " " << i;
    }
  }
}

}  // namespace
