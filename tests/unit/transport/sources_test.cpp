// Pollutant sources: containment at edges, exact injected mass, time overlap, dry-source ledger.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "sphflood/core/error.hpp"
#include "sphflood/transport/sources.hpp"

namespace {

using namespace sphflood;
using transport::Disc;
using transport::MaskGrid;
using transport::Polygon;
using transport::Region;
using transport::Source;
using transport::SourceSet;

double pollutant_mass(const particles::FluidParticles& f, std::size_t n) {
  double m = 0.0;
  for (std::size_t i = 0; i < n; ++i) m += f.mass[i] / kWaterDensity * f.conc[i];
  return m;
}

// A 20 x 20 lattice of unit-spaced particles with unequal masses, centres at (a + 0.5, b + 0.5),
// plus `ghosts` rows after the fluid ones (sources must leave them alone).
particles::FluidParticles lattice(std::size_t ghosts = 0) {
  particles::FluidParticles f;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> mass(500.0, 1500.0);
  for (int a = 0; a < 20; ++a)
    for (int b = 0; b < 20; ++b) f.add(a + 0.5, b + 0.5, mass(rng), kWaterDensity, 1.2, 0.1);
  for (std::size_t g = 0; g < ghosts; ++g) f.add(10.5, 10.5, 1000.0, kWaterDensity, 1.2, 0.0);
  return f;
}

TEST(SourceRegion, DiscIsClosedAndIsAnIntervalIn1D) {
  const Region disc(Disc{Vec2(1.0, 2.0), 0.5});
  EXPECT_TRUE(disc.contains(Vec2(1.0, 2.0)));
  EXPECT_TRUE(disc.contains(Vec2(1.5, 2.0)));  // on the circle
  EXPECT_TRUE(disc.contains(Vec2(1.0, 1.5)));
  EXPECT_FALSE(disc.contains(Vec2(1.5000001, 2.0)));
  EXPECT_FALSE(disc.contains(Vec2(1.4, 2.4)));  // inside the bounding box, outside the circle
  // 1-D: the interval [0.5, 1.5] whatever y the centre has.
  EXPECT_TRUE(disc.contains(Vec2(0.5, 0.0), 1));
  EXPECT_TRUE(disc.contains(Vec2(1.5, 0.0), 1));
  EXPECT_FALSE(disc.contains(Vec2(1.50001, 0.0), 1));
  EXPECT_FALSE(disc.contains(Vec2(1.0, 0.0), 2));
  EXPECT_THROW(Region(Disc{Vec2(0.0, 0.0), 0.0}), InputError);
  EXPECT_THROW(Region(Disc{Vec2(0.0, 0.0), -1.0}), InputError);
}

TEST(SourceRegion, PolygonEvenOddWithEdgesAndVerticesInside) {
  // An L shape (concave): the notch [1, 2] x [1, 2] is outside.
  const Region l_shape(
      Polygon{{Vec2(0, 0), Vec2(2, 0), Vec2(2, 1), Vec2(1, 1), Vec2(1, 2), Vec2(0, 2)}});
  EXPECT_TRUE(l_shape.contains(Vec2(0.5, 0.5)));
  EXPECT_TRUE(l_shape.contains(Vec2(1.5, 0.5)));
  EXPECT_TRUE(l_shape.contains(Vec2(0.5, 1.5)));
  EXPECT_FALSE(l_shape.contains(Vec2(1.5, 1.5)));  // the notch
  EXPECT_FALSE(l_shape.contains(Vec2(2.5, 0.5)));
  EXPECT_FALSE(l_shape.contains(Vec2(-0.1, 1.0)));
  // Every edge and vertex is inside (closed polygon), including the notch's edges.
  EXPECT_TRUE(l_shape.contains(Vec2(0.0, 1.0)));
  EXPECT_TRUE(l_shape.contains(Vec2(2.0, 0.5)));
  EXPECT_TRUE(l_shape.contains(Vec2(1.5, 1.0)));
  EXPECT_TRUE(l_shape.contains(Vec2(1.0, 1.5)));
  EXPECT_TRUE(l_shape.contains(Vec2(2.0, 1.0)));
  EXPECT_TRUE(l_shape.contains(Vec2(0.0, 0.0)));
  EXPECT_FALSE(l_shape.contains(Vec2(1.0 + 1e-6, 1.0 + 1e-6)));
  // Clockwise order gives the same set.
  const Region cw(
      Polygon{{Vec2(0, 2), Vec2(1, 2), Vec2(1, 1), Vec2(2, 1), Vec2(2, 0), Vec2(0, 0)}});
  EXPECT_FALSE(cw.contains(Vec2(1.5, 1.5)));
  EXPECT_TRUE(cw.contains(Vec2(1.5, 0.5)));
  // Even-odd: a pentagram's central pentagon is crossed twice, so it is outside.
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) {
    const double a = kPi / 2 + k * 4 * kPi / 5;
    star.emplace_back(std::cos(a), std::sin(a));
  }
  const Region pentagram(Polygon{star});
  EXPECT_FALSE(pentagram.contains(Vec2(0.0, 0.0)));
  EXPECT_TRUE(pentagram.contains(Vec2(0.0, 0.8)));  // in the upper point
  EXPECT_THROW(Region(Polygon{{Vec2(0, 0), Vec2(1, 1)}}), InputError);
  EXPECT_THROW(Region(Polygon{{Vec2(0, 0), Vec2(1, 1), Vec2(2, 2)}}), InputError);  // no area
}

TEST(SourceRegion, MaskCellsAreHalfOpenAndOutsideIsOutside) {
  MaskGrid m;
  m.origin = Vec2(10.0, 20.0);
  m.dx = 2.0;
  m.dy = 1.0;
  m.nx = 3;
  m.ny = 2;
  m.inside = {0, 1, 0,   // j = 0 (south): only cell (1, 0) = [12, 14) x [20, 21)
              0, 0, 1};  // j = 1: cell (2, 1) = [14, 16) x [21, 22)
  const Region r(m);
  EXPECT_EQ(m.inside_count(), 2u);
  EXPECT_TRUE(r.contains(Vec2(13.0, 20.5)));
  EXPECT_TRUE(r.contains(Vec2(12.0, 20.0)));  // lower-left corner of the cell belongs to it
  EXPECT_FALSE(r.contains(Vec2(11.999, 20.5)));
  EXPECT_TRUE(r.contains(Vec2(15.0, 21.5)));
  EXPECT_FALSE(r.contains(Vec2(14.0, 20.5)));  // east edge of (1, 0) is cell (2, 0): not flagged
  EXPECT_FALSE(r.contains(Vec2(13.0, 21.0)));  // north edge of (1, 0) is cell (1, 1)
  EXPECT_FALSE(r.contains(Vec2(16.0, 21.5)));  // east edge of the grid
  EXPECT_FALSE(r.contains(Vec2(15.0, 22.0)));  // north edge of the grid
  EXPECT_FALSE(r.contains(Vec2(9.0, 20.5)));
  m.inside.pop_back();
  EXPECT_THROW(Region{m}, InputError);
}

TEST(SourceSet, InstantaneousInjectsExactMassOnceAndLeavesGhostsAlone) {
  auto f = lattice(5);
  const std::size_t n = 400;
  const double before = pollutant_mass(f, n);
  SourceSet set({Source::instantaneous("spill", Region(Disc{Vec2(10.0, 10.0), 3.2}), 2.5)});
  const auto step = set.apply_initial(f, n, 2);
  // Expected: c0 times the water volume of exactly the particles within 3.2 m.
  double volume = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (std::hypot(f.x[i] - 10.0, f.y[i] - 10.0) <= 3.2)
      volume += f.mass[i] / kWaterDensity, ++count;
  EXPECT_EQ(count, 32);
  EXPECT_NEAR(step.injected_kg, 2.5 * volume, 1e-12 * 2.5 * volume);
  EXPECT_NEAR(pollutant_mass(f, n) - before, step.injected_kg, 1e-13 * pollutant_mass(f, n));
  EXPECT_EQ(set.ledger().injected_kg, step.injected_kg);
  EXPECT_EQ(set.ledger().per_source[0].injected_kg, step.injected_kg);
  EXPECT_TRUE(set.ledger().per_source[0].released);
  for (std::size_t i = 0; i < n; ++i) {
    const bool in = std::hypot(f.x[i] - 10.0, f.y[i] - 10.0) <= 3.2;
    EXPECT_DOUBLE_EQ(f.conc[i], in ? 2.6 : 0.1) << i;
  }
  for (std::size_t g = n; g < f.size(); ++g) EXPECT_EQ(f.conc[g], 0.0);
  // Neither a second apply_initial nor the first step repeats it.
  EXPECT_EQ(set.apply_initial(f, n, 2).injected_kg, 0.0);
  EXPECT_EQ(set.apply(f, n, 2, 0.0, 0.1).injected_kg, 0.0);
  EXPECT_EQ(set.ledger().injected_kg, step.injected_kg);
}

TEST(SourceSet, InstantaneousLaterReleaseFallsInItsStep) {
  auto f = lattice();
  SourceSet set({Source::instantaneous("late", Region(Disc{Vec2(5.0, 5.0), 1.0}), 1.0, 2.0)});
  EXPECT_EQ(set.apply_initial(f, 400, 2).injected_kg, 0.0);
  EXPECT_EQ(set.apply(f, 400, 2, 0.0, 1.5).injected_kg, 0.0);
  EXPECT_EQ(set.apply(f, 400, 2, 1.5, 2.0).injected_kg > 0.0, true);  // t0 = t_end: (1.5, 2]
  const double total = set.ledger().injected_kg;
  EXPECT_EQ(set.apply(f, 400, 2, 2.0, 2.5).injected_kg, 0.0);
  EXPECT_EQ(set.ledger().injected_kg, total);
}

TEST(SourceSet, ContinuousOverUnequalStepsInjectsRateTimesOverlap) {
  auto f = lattice();
  const std::size_t n = 400;
  const double rate = 0.37, t0 = 0.55, t1 = 4.1;
  SourceSet set({Source::continuous(
      "outfall", Region(Polygon{{Vec2(2, 2), Vec2(9, 3), Vec2(5, 8)}}), rate, t0, t1)});
  const double m0 = pollutant_mass(f, n);
  set.apply_initial(f, n, 2);
  // Unequal steps, the first containing t0, one ending exactly on an odd time, the last past t1.
  std::vector<double> times{0.0, 0.3, 0.71, 0.72, 1.3333, 2.0, 2.9, 3.95, 4.3, 5.0};
  double injected_steps = 0.0;
  for (std::size_t k = 1; k < times.size(); ++k) {
    const double expected =
        rate * std::max(0.0, std::min(times[k], t1) - std::max(times[k - 1], t0));
    const auto step = set.apply(f, n, 2, times[k - 1], times[k]);
    EXPECT_NEAR(step.injected_kg, expected, 1e-12 * rate) << k;
    injected_steps += step.injected_kg;
  }
  const double expected = rate * (t1 - t0);
  EXPECT_NEAR(set.ledger().injected_kg, expected, 1e-12 * expected);
  EXPECT_NEAR(injected_steps, expected, 1e-12 * expected);
  EXPECT_NEAR(pollutant_mass(f, n) - m0, set.ledger().injected_kg, 1e-12 * expected);
  EXPECT_EQ(set.ledger().not_injected_kg, 0.0);
  // Every particle inside got the same dC; outside ones none.
  const Region region = set.sources()[0].region;
  double dc = -1.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (region.contains(Vec2(f.x[i], f.y[i]))) {
      if (dc < 0.0) dc = f.conc[i] - 0.1;
      EXPECT_NEAR(f.conc[i] - 0.1, dc, 1e-12) << i;
    } else {
      EXPECT_EQ(f.conc[i], 0.1) << i;
    }
  }
  EXPECT_GT(dc, 0.0);
}

TEST(SourceSet, ContinuousWithOpenEndAndWithinOneStep) {
  auto f = lattice();
  SourceSet set;
  set.add(Source::continuous("open", Region(Disc{Vec2(3.0, 3.0), 2.0}), 2.0, 1.0,
                             std::numeric_limits<double>::infinity()));
  set.add(Source::continuous("pulse", Region(Disc{Vec2(15.0, 15.0), 2.0}), 3.0, 0.25, 0.5));
  const auto step = set.apply(f, 400, 2, 0.0, 10.0);  // the whole pulse inside one step
  EXPECT_NEAR(set.ledger().per_source[0].injected_kg, 2.0 * 9.0, 1e-12 * 18.0);
  EXPECT_NEAR(set.ledger().per_source[1].injected_kg, 3.0 * 0.25, 1e-12 * 0.75);
  EXPECT_NEAR(step.injected_kg, 18.75, 1e-12 * 18.75);
}

TEST(SourceSet, OverlappingSourcesAdd) {
  auto f = lattice();
  const std::size_t n = 400;
  SourceSet set({Source::instantaneous("a", Region(Disc{Vec2(8.0, 10.0), 3.0}), 1.0),
                 Source::instantaneous("b", Region(Disc{Vec2(12.0, 10.0), 3.0}), 2.0)});
  set.apply_initial(f, n, 2);
  int both = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const bool a = std::hypot(f.x[i] - 8.0, f.y[i] - 10.0) <= 3.0;
    const bool b = std::hypot(f.x[i] - 12.0, f.y[i] - 10.0) <= 3.0;
    both += a && b;
    EXPECT_DOUBLE_EQ(f.conc[i], 0.1 + (a ? 1.0 : 0.0) + (b ? 2.0 : 0.0)) << i;
  }
  EXPECT_GT(both, 0);
  const auto& l = set.ledger();
  EXPECT_DOUBLE_EQ(l.injected_kg, l.per_source[0].injected_kg + l.per_source[1].injected_kg);
  EXPECT_NEAR(
      pollutant_mass(f, n) - 0.1 *
                                 [&] {
                                   double v = 0.0;
                                   for (std::size_t i = 0; i < n; ++i)
                                     v += f.mass[i] / kWaterDensity;
                                   return v;
                                 }(),
      l.injected_kg, 1e-12 * l.injected_kg);
}

TEST(SourceSet, DrySourcesAreRecordedNotInjected) {
  auto f = lattice();
  const std::size_t n = 400;
  const double m0 = pollutant_mass(f, n);
  SourceSet set({Source::continuous("dry rate", Region(Disc{Vec2(50.0, 50.0), 2.0}), 0.5, 0.0, 3.0),
                 Source::instantaneous("dry spill", Region(Disc{Vec2(-10.0, 5.0), 1.0}), 1.0),
                 Source::continuous("wet", Region(Disc{Vec2(5.0, 5.0), 2.0}), 1.0, 0.0, 3.0)});
  ::testing::internal::CaptureStderr();
  set.apply_initial(f, n, 2);
  set.apply(f, n, 2, 0.0, 1.0);
  set.apply(f, n, 2, 1.0, 4.0);
  const std::string log = ::testing::internal::GetCapturedStderr();
  // One warning per dry source, however many steps it stays dry; none for the wet one.
  const auto count = [&](const std::string& what) {
    std::size_t c = 0;
    for (auto p = log.find(what); p != std::string::npos; p = log.find(what, p + 1)) ++c;
    return c;
  };
  EXPECT_EQ(count("warning: source 'dry rate'"), 1u) << log;
  EXPECT_EQ(count("warning: source 'dry spill'"), 1u) << log;
  EXPECT_EQ(count("'wet'"), 0u) << log;
  const auto& l = set.ledger();
  EXPECT_NEAR(l.per_source[0].not_injected_kg, 1.5, 1e-14);
  EXPECT_NEAR(l.per_source[0].dry_time_s, 3.0, 1e-14);
  EXPECT_EQ(l.per_source[0].injected_kg, 0.0);
  EXPECT_TRUE(l.per_source[1].released);
  EXPECT_TRUE(l.per_source[1].dry_release);
  EXPECT_EQ(l.per_source[1].injected_kg, 0.0);
  EXPECT_NEAR(l.per_source[2].injected_kg, 3.0, 1e-12 * 3.0);
  EXPECT_NEAR(l.not_injected_kg, 1.5, 1e-14);
  EXPECT_NEAR(l.injected_kg, 3.0, 1e-12 * 3.0);
  EXPECT_NEAR(pollutant_mass(f, n) - m0, 3.0, 1e-12 * 3.0);
}

TEST(SourceSet, OneDimensionalDiscIsAnInterval) {
  particles::FluidParticles f;
  for (int k = 0; k < 10; ++k) f.add(k + 0.5, 0.0, 100.0, 100.0, 1.2);
  // Centre y = 7 would miss every particle in 2-D; in 1-D only x counts: x in [2, 5].
  SourceSet set({Source::instantaneous("line", Region(Disc{Vec2(3.5, 7.0), 1.5}), 4.0)});
  set.apply_initial(f, 10, 1);
  for (int k = 0; k < 10; ++k) EXPECT_EQ(f.conc[k], (k >= 2 && k <= 4) ? 4.0 : 0.0) << k;
  EXPECT_NEAR(set.ledger().injected_kg, 3 * 100.0 / kWaterDensity * 4.0, 1e-15);
}

TEST(SourceSet, InvalidSourcesNameThemselves) {
  const Region r(Disc{Vec2(0.0, 0.0), 1.0});
  try {
    Source::continuous("outfall 3", r, 1.0, 5.0, 2.0);
    FAIL() << "end before start accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("outfall 3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("before start"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Source::continuous("x", r, -1.0, 0.0, 1.0), InputError);
  EXPECT_THROW(Source::instantaneous("x", r, std::nan(""), 0.0), InputError);
  EXPECT_THROW(Source::instantaneous("x", r, 1.0, -1.0), InputError);
}

}  // namespace
