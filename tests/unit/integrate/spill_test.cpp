// Spills that bring their own liquid, on a dry plane slope: the domain holds exactly the released
// volume, the pollutant is C0 times it, the water runs downslope, and a checkpoint taken during
// the release resumes bit for bit.
#include <gtest/gtest.h>

#include <cmath>

#include "sphflood/boundaries/spill.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"

namespace {

using namespace sphflood;

// A 60 x 30 m plane falling 5 % towards +x, 1 m cells, walled; the spill disc near the top.
struct Slope {
  static constexpr double kSpacing = 1.0, kKappa = 1.2;
  terrain::Dem dem = terrain::Dem::from_function(60, 30, 1.0, [](double x, double) { return 10.0 - 0.05 * x; });
  terrain::BedParticles bed{dem, terrain::Roughness{0.03, {}, "constant"}};
  terrain::BedSampler sampler{bed};

  boundaries::Spill spill(boundaries::SpillRelease r) const {
    r.centre = Vec2(12.0, 15.0);
    r.radius = 4.0;
    r.c0 = 2.5;
    auto slots = boundaries::disc_slots(Vec2(0.0, 0.0), kSpacing, r.centre, r.radius, [](const Vec2&) { return true; });
    return boundaries::Spill(r, std::move(slots), kSpacing, kKappa);
  }
  integrate::SimulationConfig config(boundaries::SpillRelease r) const {
    integrate::SimulationConfig c;
    c.walls.x_min = c.walls.y_min = 0.0;
    c.walls.x_max = 60.0;
    c.walls.y_max = 30.0;
    c.reorder_every = 7;
    c.spills.push_back(spill(r));
    return c;
  }
};

boundaries::SpillRelease volume(double v) {
  boundaries::SpillRelease r;
  r.name = "tanker";
  r.volume = v;
  return r;
}

boundaries::SpillRelease rate(double q, double duration) {
  boundaries::SpillRelease r;
  r.name = "pipe";
  r.rate = q;
  r.duration = duration;
  return r;
}

double centroid_x(const integrate::Simulation& s) {
  double mx = 0.0, m = 0.0;
  for (std::size_t i = 0; i < s.fluid_count(); ++i) mx += s.particles().mass[i] * s.particles().x[i], m += s.particles().mass[i];
  return mx / m;
}

// Round-off of a sum of N particle masses of similar size: N eps relative at worst; 1e-12 is
// that bound for N up to ~4500, far above the few hundred particles here.
constexpr double kRoundOff = 1e-12;

TEST(Spill, VolumeOnADrySlopeIsExactAndRunsDownhill) {
  const Slope c;
  const double v = 12.0;
  integrate::Simulation s(particles::FluidParticles{}, c.config(volume(v)), &c.sampler);
  // Released at t = 0 on every lattice point of the disc (49 of the 1 m lattice in r = 4 m).
  EXPECT_EQ(s.fluid_count(), s.spills()[0].slot_count());
  EXPECT_NEAR(s.water_mass(), kWaterDensity * v, kRoundOff * kWaterDensity * v);
  const double x0 = centroid_x(s);
  EXPECT_NEAR(x0, 12.0, 1e-9);  // the slots are symmetric about the centre
  s.advance(20.0);
  EXPECT_EQ(s.removals().count(), 0u);
  EXPECT_NEAR(s.water_mass(), kWaterDensity * v, kRoundOff * kWaterDensity * v);
  EXPECT_NEAR(s.pollutant_mass(), 2.5 * v, kRoundOff * 2.5 * v);
  const auto b = s.pollutant_balance();
  EXPECT_NEAR(b.spilled, 2.5 * v, kRoundOff * 2.5 * v);
  EXPECT_NEAR(b.relative_residual(), 0.0, kRoundOff);
  // Downslope (+x): the front of a 0.24 m deep disc on a 5 % slope runs metres in 20 s; 2 m is
  // far beyond any spreading noise, which is symmetric and leaves the centroid where it was.
  EXPECT_GT(centroid_x(s), x0 + 2.0);
}

TEST(Spill, RateFillsTheDomainAtQTimesTAtEveryOutputTime) {
  const Slope c;
  const double q = 0.4, duration = 12.0;
  integrate::Simulation s(particles::FluidParticles{}, c.config(rate(q, duration)), &c.sampler);
  EXPECT_EQ(s.fluid_count(), 0u);  // nothing is released at t = 0
  for (const double t : {0.5, 2.0, 5.0, 8.25, 12.0, 16.0, 20.0}) {
    s.advance(t);  // lands on t: the spill settles what it owes there
    const double expected = q * std::min(t, duration);
    EXPECT_NEAR(s.water_mass(), kWaterDensity * expected, kRoundOff * kWaterDensity * expected) << "t = " << t;
    EXPECT_NEAR(s.pollutant_mass(), 2.5 * expected, kRoundOff * 2.5 * expected) << "t = " << t;
    EXPECT_NEAR(s.spills()[0].ledger().volume_in, expected, kRoundOff * expected) << "t = " << t;
  }
  EXPECT_GT(s.spills()[0].ledger().particles_in, 10);
  EXPECT_EQ(s.removals().count(), 0u);
}

TEST(Spill, CheckpointDuringTheReleaseResumesBitForBit) {
  const Slope c;
  integrate::Simulation whole(particles::FluidParticles{}, c.config(rate(0.4, 6.0)), &c.sampler);
  whole.advance(8.0);
  integrate::Simulation first(particles::FluidParticles{}, c.config(rate(0.4, 6.0)), &c.sampler);
  while (first.time() < 3.1) first.advance_step(8.0);
  StateRecord state;
  first.save(state);
  integrate::Simulation resumed = integrate::Simulation::restore(state, c.config(rate(0.4, 6.0)), &c.sampler);
  resumed.advance(8.0);
  ASSERT_EQ(resumed.steps(), whole.steps());
  ASSERT_EQ(resumed.fluid_count(), whole.fluid_count());
  for (std::size_t i = 0; i < whole.fluid_count(); ++i) {
    ASSERT_EQ(whole.particles().x[i], resumed.particles().x[i]) << i;
    ASSERT_EQ(whole.particles().mass[i], resumed.particles().mass[i]) << i;
    ASSERT_EQ(whole.particles().depth[i], resumed.particles().depth[i]) << i;
    ASSERT_EQ(whole.particles().conc[i], resumed.particles().conc[i]) << i;
  }
  EXPECT_EQ(whole.spills()[0].ledger().volume_in, resumed.spills()[0].ledger().volume_in);
  // A record without the spill is refused for a run with it, and the other way round.
  EXPECT_THROW(integrate::Simulation::restore(state, integrate::SimulationConfig{}, &c.sampler), InputError);
}

TEST(Spill, SlotsAreTheLatticePointsOfTheDiscNearestFirst) {
  const auto slots = boundaries::disc_slots(Vec2(0.0, 0.0), 1.0, Vec2(5.0, 5.0), 1.0, [](const Vec2&) { return true; });
  // Points (i + 1/2, j + 1/2) within 1 m of (5, 5): the four at 0.71 m.
  ASSERT_EQ(slots.size(), 4u);
  for (const auto& p : slots) EXPECT_NEAR((p - Vec2(5.0, 5.0)).norm(), std::sqrt(0.5), 1e-12);
  const auto none = boundaries::disc_slots(Vec2(0.0, 0.0), 1.0, Vec2(5.0, 5.0), 1.0, [](const Vec2&) { return false; });
  EXPECT_TRUE(none.empty());
}

}  // namespace
