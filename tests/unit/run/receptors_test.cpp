// Receptors: the threshold passage of a concentration series, and receptors in a slug of
// pollutant carried by uniform flow with D = 0, against the exact passage times.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/run/receptors.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"
#include "support/particle_sets.hpp"

namespace {

using namespace sphflood;
using run::Exceedance;
using sphflood::testing::square_lattice;

// A series with two spells above 1.0: the times, peak, duration and trapezoidal dose by hand.
TEST(Exceedance, TimesPeakDurationAndDoseOfASeries) {
  Exceedance x(1.0);
  const double t[] = {0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0};
  const double c[] = {0.0, 0.5, 1.5, 2.5, 0.5, 1.0, 1.0};
  for (int k = 0; k < 7; ++k) x.add(c[k], t[k]);
  EXPECT_TRUE(x.reached());
  EXPECT_EQ(x.first_above(), 2.0);
  EXPECT_EQ(x.peak(), 2.5);
  EXPECT_EQ(x.peak_time(), 3.0);
  EXPECT_EQ(x.episodes(), 2);
  // Above at the end (C = 1.0 >= 1.0): not back below, though it was at t = 4 s.
  EXPECT_TRUE(x.above());
  EXPECT_TRUE(std::isnan(x.back_below()));
  // Intervals starting above: [2, 3], [3, 4], [5, 6].
  EXPECT_EQ(x.duration(), 3.0);
  // (0 + 0.5 + 0.5 + 1.5 + 1.5 + 2.5 + 2.5 + 0.5 + 0.5 + 1.0 + 1.0 + 1.0) / 2.
  EXPECT_DOUBLE_EQ(x.dose(), 6.5);
  // The state round trip gives the same passage.
  Exceedance y(1.0);
  y.set_state(x.state());
  x.add(0.0, 7.0);
  y.add(0.0, 7.0);
  EXPECT_EQ(x.state(), y.state());
  EXPECT_EQ(y.back_below(), 7.0);
  EXPECT_FALSE(y.above());
}

TEST(Exceedance, NeverAboveIsNotReached) {
  Exceedance x(0.1);
  for (int k = 0; k < 5; ++k) x.add(0.09 * k / 4.0, k);
  EXPECT_FALSE(x.reached());
  EXPECT_TRUE(std::isnan(x.first_above()));
  EXPECT_TRUE(std::isnan(x.back_below()));
  EXPECT_EQ(x.duration(), 0.0);
  EXPECT_EQ(x.episodes(), 0);
  EXPECT_EQ(x.peak(), 0.09);
}

// The particles as the samplers see them.
io::ParticleFields fields(const integrate::Simulation& sim) {
  const auto& p = sim.particles();
  const std::size_t n = sim.fluid_count();
  const auto s = [n](const std::vector<double>& v) { return std::span<const double>(v.data(), n); };
  return {s(p.x), s(p.y), s(p.mass), s(p.rho), s(p.h), s(p.h0), s(p.u_full), s(p.v_full), s(p.conc), s(p.bed)};
}

// A slug C = 1 on [40, 80] x [4, 36] m in water 1 m deep flowing at u = 2 m/s along x on a flat
// frictionless bed, doubly periodic 260 m x 64 m, 4 m lattice (kernel support 9.6 m), D = 0:
// the slug moves rigidly, so C at a point x_r in its lane is 1/2 when a slug edge passes it (the
// particles are symmetric about edges on lattice midpoints) and the threshold 1/2 is crossed at
// (x_r - 80) / u going up and (x_r - 40) / u going down: above for L / u = 20 s.
TEST(Receptors, SlugInUniformFlowPassesAtTheExactTimes) {
  constexpr double dx = 4.0, Lx = 260.0, Ly = 64.0, u = 2.0, x_front = 80.0, x_tail = 40.0, t_end = 80.0;
  const auto slug = [&](double x, double y) { return x > x_tail && x < x_front && y > 4.0 && y < 36.0 ? 1.0 : 0.0; };
  particles::FluidParticles f = square_lattice({.dx = dx, .x_hi = Lx, .y_hi = Ly, .conc = slug, .u = u});
  integrate::SimulationConfig config;
  config.periodic.x = config.periodic.y = true;
  config.periodic.x_hi = Lx;
  config.periodic.y_hi = Ly;
  config.diffusivity.model = transport::DiffusivityModel::kNone;
  config.cfl = 0.4;  // uniform flow on a flat bed, as the verify box cases
  integrate::Simulation sim(std::move(f), config);

  // The output grid is the DEM grid (2 m cells, local = map coordinates), flat bed at 0.
  const terrain::Dem dem = terrain::Dem::from_function(130, 32, 2.0, [](double, double) { return 0.0; });
  const terrain::BedParticles bed(dem, terrain::Roughness{});
  const terrain::BedSampler sampler(bed);
  const double dry = 0.001;
  io::GridSampler grid(dem.geo, std::vector<double>(dem.elevation.size(), 0.0), dry);
  const auto point = [](const char* name, double x, double y) {
    scene::ReceptorSpec r;
    r.name = name;
    r.centre = Vec2(x, y);
    r.threshold = 0.5;
    return r;
  };
  std::vector<scene::ReceptorSpec> specs{point("mid", 120.0, 20.0), point("dry lane", 120.0, 50.0),
                                         point("late", 230.0, 20.0)};
  scene::ReceptorSpec disc = point("disc", 160.0, 20.0);
  disc.shape = scene::ReceptorShape::kDisc;
  disc.radius = 5.0;
  specs.push_back(disc);
  run::ReceptorMonitor monitor(specs, dem, dem.geo, sampler, dry);
  std::optional<run::ReceptorMonitor> resumed;  // restored from a checkpoint at 30 s

  double dt_max = 0.0;
  const auto observe = [&] {
    const io::ParticleFields p = fields(sim);
    grid.sample(p);
    monitor.track(grid, p, sim.time());
    if (resumed) resumed->track(grid, p, sim.time());
  };
  observe();
  while (sim.time() < t_end) {
    sim.advance_step(t_end);
    dt_max = std::max(dt_max, sim.last_dt());
    observe();
    if (!resumed && sim.time() >= 30.0) {
      StateRecord r;
      monitor.save(r);
      resumed.emplace(specs, dem, dem.geo, sampler, dry);
      resumed->restore(r);
    }
  }

  // Point in the slug's lane: up at (120 - 80) / 2 = 20 s, down at 40 s, within one step
  // after (a crossing is seen at the first step end past it; 1e-9 s allows round-off).
  const Exceedance& mid = monitor.passages(0)[0];
  std::printf("[ measured ] point: up %.4f s, down %.4f s, above %.4f s, dose %.4f kg s/m3, peak %.15g, dt_max %.4f s\n",
              mid.first_above(), mid.back_below(), mid.duration(), mid.dose(), mid.peak(), dt_max);
  ASSERT_TRUE(mid.reached());
  EXPECT_GE(mid.first_above(), (120.0 - x_front) / u - 1e-9);
  EXPECT_LE(mid.first_above(), (120.0 - x_front) / u + dt_max);
  EXPECT_GE(mid.back_below(), (120.0 - x_tail) / u - 1e-9);
  EXPECT_LE(mid.back_below(), (120.0 - x_tail) / u + dt_max);
  EXPECT_NEAR(mid.duration(), (x_front - x_tail) / u, dt_max);
  EXPECT_EQ(mid.episodes(), 1);
  // The plateau is C = 1 up to round-off (a Shepard average of ones).
  EXPECT_NEAR(mid.peak(), 1.0, 1e-12);
  EXPECT_GT(mid.peak_time(), mid.first_above());
  EXPECT_LT(mid.peak_time(), mid.back_below());
  // The dose of a rigid slug is L / u x 1 kg/m^3 (the smoothed edges are antisymmetric about 1/2);
  // the trapezoidal sum over steps of at most dt_max leaves less than dt_max x 1 kg/m^3.
  EXPECT_NEAR(mid.dose(), (x_front - x_tail) / u, dt_max);

  // A lane the slug never enters (14 m beyond its side, more than the 9.6 m kernel support).
  const Exceedance& dry_lane = monitor.passages(1)[0];
  EXPECT_FALSE(dry_lane.reached());
  EXPECT_TRUE(std::isnan(dry_lane.first_above()));
  EXPECT_EQ(dry_lane.peak(), 0.0);
  EXPECT_EQ(dry_lane.dose(), 0.0);

  // Reached at (230 - 80) / 2 = 75 s and still above when the run ends at 80 s.
  const Exceedance& late = monitor.passages(2)[0];
  ASSERT_TRUE(late.reached());
  EXPECT_LE(late.first_above(), (230.0 - x_front) / u + dt_max);
  EXPECT_TRUE(late.above());
  EXPECT_TRUE(std::isnan(late.back_below()));
  EXPECT_NEAR(late.duration(), t_end - (230.0 - x_front) / u, dt_max);

  // The disc: the maximum over its cells is above from the front's reaching the most upstream
  // cell centre until the tail leaves the most downstream one.
  double x_min = 1e300, x_max = -1e300;
  for (const std::size_t k : monitor.cells(3)) {
    const Vec2 c = dem.geo.cell_centre_local(static_cast<int>(k % 130), static_cast<int>(k / 130));
    x_min = std::min(x_min, c.x());
    x_max = std::max(x_max, c.x());
    EXPECT_LE((c - Vec2(160.0, 20.0)).norm(), 5.0);
  }
  EXPECT_EQ(monitor.cells(3).size(), 16u);  // the 2 m cell centres within 5 m of (160, 20)
  const Exceedance& area = monitor.passages(3)[0];
  std::printf("[ measured ] disc: cells %zu, x %.1f .. %.1f, up %.4f s, down %.4f s, above %.4f s\n",
              monitor.cells(3).size(), x_min, x_max, area.first_above(), area.back_below(), area.duration());
  ASSERT_TRUE(area.reached());
  EXPECT_GE(area.first_above(), (x_min - x_front) / u - 1e-9);
  EXPECT_LE(area.first_above(), (x_min - x_front) / u + dt_max);
  EXPECT_GE(area.back_below(), (x_max - x_tail) / u - 1e-9);
  EXPECT_LE(area.back_below(), (x_max - x_tail) / u + dt_max);
  EXPECT_NEAR(area.duration(), (x_max - x_min + x_front - x_tail) / u, dt_max);

  // The monitor restored from the checkpoint at 60 s ends where the uninterrupted one does.
  ASSERT_TRUE(resumed);
  EXPECT_EQ(resumed->results(), monitor.results());
}

}  // namespace
