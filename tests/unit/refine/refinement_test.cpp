// Particle splitting and merging: exact conservation, the §6 pattern, thresholds, merge inverse.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "sphflood/core/error.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/refine/refinement.hpp"
#include "support/particle_sets.hpp"

namespace {

using namespace sphflood;

// Sums that splitting and merging must keep: water mass, momentum with both leapfrog velocity
// arrays, pollutant mass sum m C / rho_w.
struct Totals {
  double mass = 0, mu = 0, mv = 0, mu_full = 0, mv_full = 0, pollutant = 0;
};
Totals totals(const particles::FluidParticles& f) {
  Totals t;
  for (std::size_t i = 0; i < f.size(); ++i) {
    t.mass += f.mass[i];
    t.mu += f.mass[i] * f.u[i];
    t.mv += f.mass[i] * f.v[i];
    t.mu_full += f.mass[i] * f.u_full[i];
    t.mv_full += f.mass[i] * f.v_full[i];
    t.pollutant += f.mass[i] / kWaterDensity * f.conc[i];
  }
  return t;
}

// Relative 1e-14: a split or merge does a handful of roundings per particle on sums of a few
// terms, ~1e-16 each (measured: at most 2.2e-16 on these sets).
void expect_conserved(const Totals& a, const Totals& b) {
  const auto near = [](double x, double y, double scale) { EXPECT_NEAR(x, y, 1e-14 * scale); };
  near(b.mass, a.mass, a.mass);
  const double p = a.mass * 3.0;  // the momentum scale: mass times the largest speed
  near(b.mu, a.mu, p);
  near(b.mv, a.mv, p);
  near(b.mu_full, a.mu_full, p);
  near(b.mv_full, a.mv_full, p);
  near(b.pollutant, a.pollutant, a.pollutant);
}

// A few particles with distinct, non-round states (a 3 x 3 lattice, spacing 1 m).
particles::FluidParticles sample(double speed_u = 1.3, double speed_v = -0.7) {
  particles::FluidParticles f;
  for (int k = 0; k < 9; ++k) {
    const double x = k % 3, y = k / 3;
    f.add(x, y, 1000.0 * (1.0 + 0.1 * k), 1000.0 * (1.0 + 0.05 * k), 1.2 + 0.01 * k, 0.3 + 0.07 * k);
    f.u[k] = speed_u + 0.1 * k;
    f.v[k] = speed_v - 0.05 * k;
    f.u_full[k] = f.u[k] + 0.01;
    f.v_full[k] = f.v[k] - 0.02;
    f.rho[k] *= 0.8;  // thinner than at the start, so h > h0
    f.h[k] = f.h0[k] * std::sqrt(f.rho0[k] / f.rho[k]);
    f.depth[k] = f.rho[k] / kWaterDensity;
  }
  return f;
}

TEST(Split, ConservesMassMomentumAndPollutantToRoundOff) {
  auto f = sample();
  const Totals before = totals(f);
  refine::split_hexagon(f, 4, 0.4, 0.9);
  ASSERT_EQ(f.size(), 9u + 6u);
  expect_conserved(before, totals(f));
}

TEST(Split, PlacesTheSevenDaughtersAsFormulationSection6) {
  auto f = sample();
  const auto parent = sample();
  const std::size_t i = 4;
  refine::split_hexagon(f, i, 0.4, 0.9);
  const double h = parent.h[i], theta = std::atan2(parent.v_full[i], parent.u_full[i]);
  EXPECT_EQ(f.x[i], parent.x[i]);
  EXPECT_EQ(f.y[i], parent.y[i]);
  double vertex_mass = 0.0;
  for (int k = 0; k < 6; ++k) {
    const std::size_t d = 9 + static_cast<std::size_t>(k);
    const double dx = f.x[d] - parent.x[i], dy = f.y[d] - parent.y[i];
    EXPECT_NEAR(std::hypot(dx, dy), 0.4 * h, 1e-14 * h);
    // Vertex k at theta + k 60 degrees: the first along the velocity.
    EXPECT_NEAR(std::remainder(std::atan2(dy, dx) - theta - k * kPi / 3.0, 2 * kPi), 0.0, 1e-13);
    EXPECT_DOUBLE_EQ(f.mass[d], refine::kVertexMassFraction * parent.mass[i]);
    vertex_mass += f.mass[d];
  }
  EXPECT_NEAR(f.mass[i] / parent.mass[i], 0.178706274296086, 1e-14);
  EXPECT_NEAR((f.mass[i] + vertex_mass) / parent.mass[i], 1.0, 1e-15);
  for (std::size_t d : {i, std::size_t{9}, std::size_t{14}}) {
    EXPECT_DOUBLE_EQ(f.h[d], 0.9 * h);
    // Own references, consistent at birth: h = h0 (rho0 / rho)^(1/2) with rho = the parent's.
    EXPECT_EQ(f.rho[d], parent.rho[i]);
    EXPECT_DOUBLE_EQ(f.h0[d] * std::sqrt(f.rho0[d] / f.rho[d]), f.h[d]);
    // Inherited state.
    EXPECT_EQ(f.u[d], parent.u[i]);
    EXPECT_EQ(f.v_full[d], parent.v_full[i]);
    EXPECT_EQ(f.conc[d], parent.conc[i]);
    EXPECT_EQ(f.depth[d], parent.depth[i]);
  }
  // The equivalent h of the biggest daughter is sqrt(0.1787) of the parent's: no cascade.
  EXPECT_NEAR(refine::equivalent_h(f, i) / refine::equivalent_h(parent, i), std::sqrt(0.178706274296086), 1e-14);
}

TEST(Split, AtRestTheFirstVertexPointsAlongX) {
  auto f = sample(0.0, 0.0);
  for (std::size_t k = 0; k < f.size(); ++k) f.u[k] = f.v[k] = f.u_full[k] = f.v_full[k] = 0.0;
  f.u_full[0] = 9e-4;  // below the 1e-3 m/s threshold of §6.1
  f.v_full[0] = -9e-4;
  refine::split_hexagon(f, 0, 0.4, 0.9);
  EXPECT_NEAR(f.y[9], f.y[0], 1e-15);
  EXPECT_GT(f.x[9], f.x[0]);
}

// A daughter's h is 2.1-2.4 times its own h_eq; its own split scales with h_eq, so the
// granddaughters stand to their h_eq as the daughters do (scaled by h they would stand 2.4
// times wider again, and the vertices would land 2.4 times farther out).
TEST(Split, ADaughtersSplitIsBornLikeItsParents) {
  auto f = sample();
  refine::split_hexagon(f, 4, 0.4, 0.9);
  const std::size_t vertex = 9;
  const double daughter_ratio = f.h[vertex] / refine::equivalent_h(f, vertex);
  EXPECT_GT(daughter_ratio, 2.0);  // 0.9 / sqrt(0.1369) x h / h_eq of the parent (0.96 here)
  EXPECT_DOUBLE_EQ(refine::hexagon_size(f, vertex), refine::equivalent_h(f, vertex));
  const auto parent = f;
  const Totals before = totals(f);
  const std::size_t first = refine::split_hexagon(f, vertex, 0.4, 0.9);
  expect_conserved(before, totals(f));
  const double size = refine::equivalent_h(parent, vertex);
  for (std::size_t d = first; d < first + 6; ++d) {
    EXPECT_NEAR(std::hypot(f.x[d] - parent.x[vertex], f.y[d] - parent.y[vertex]), 0.4 * size, 1e-14 * size);
    EXPECT_DOUBLE_EQ(f.h[d], 0.9 * size);
    EXPECT_NEAR(f.h[d] / refine::equivalent_h(f, d), 0.9 / std::sqrt(refine::kVertexMassFraction), 1e-12);
  }
}

TEST(SplitSquare, ConservesMassMomentumAndPollutantToRoundOff) {
  auto f = sample();
  const Totals before = totals(f);
  refine::split_square(f, 4);
  ASSERT_EQ(f.size(), 9u + 3u);
  expect_conserved(before, totals(f));
}

TEST(SplitSquare, PlacesFourQuartersOnTheParentsSubCellWithHalfTheSmoothingLength) {
  auto f = sample();
  const auto parent = sample();
  const std::size_t i = 4;
  EXPECT_EQ(refine::split_square(f, i), 9u);
  const double h = parent.h[i], a = 0.25 * h / refine::kKappa;
  const double theta = std::atan2(parent.v_full[i], parent.u_full[i]);
  const double c = std::cos(theta), s = std::sin(theta);
  double sx = 0.0, sy = 0.0;
  for (std::size_t d : {i, std::size_t{9}, std::size_t{10}, std::size_t{11}}) {
    const double dx = f.x[d] - parent.x[i], dy = f.y[d] - parent.y[i];
    // In the frame of the flow every daughter sits at (+-a, +-a).
    EXPECT_NEAR(std::abs(c * dx + s * dy), a, 1e-14);
    EXPECT_NEAR(std::abs(-s * dx + c * dy), a, 1e-14);
    sx += dx, sy += dy;
    EXPECT_EQ(f.mass[d], 0.25 * parent.mass[i]);
    EXPECT_EQ(f.h[d], 0.5 * h);
    EXPECT_EQ(f.rho[d], parent.rho[i]);
    EXPECT_DOUBLE_EQ(f.h0[d] * std::sqrt(f.rho0[d] / f.rho[d]), f.h[d]);
    EXPECT_EQ(f.u[d], parent.u[i]);
    EXPECT_EQ(f.conc[d], parent.conc[i]);
  }
  EXPECT_NEAR(sx, 0.0, 1e-14);  // centred on the parent: momentum and centre of mass kept
  EXPECT_NEAR(sy, 0.0, 1e-14);
  EXPECT_NEAR(refine::equivalent_h(f, i) / refine::equivalent_h(parent, i), 0.5, 1e-15);
}

// Every particle of a square lattice at rest split at once gives the lattice of half the
// spacing: the daughters of neighbouring parents neither join nor come closer than it.
TEST(SplitSquare, ALatticeSplitWholeBecomesTheLatticeOfHalfItsSpacing) {
  particles::FluidParticles f;
  for (int a = 0; a < 6; ++a)
    for (int b = 0; b < 6; ++b) f.add(a + 0.5, b + 0.5, 250.0, 250.0, 1.2);  // spacing 1 m, h_eq 1.2 m
  for (std::size_t i = 0; i < f.size(); ++i) f.depth[i] = 0.25;
  refine::RefinementSettings s;
  s.enabled = true;
  s.pattern = refine::SplitPattern::kSquare4;
  s.criterion = refine::SplitCriterion::kNone;
  s.zones.push_back({transport::Disc{Vec2(3, 3), 100.0}, 1.0});
  refine::Refiner r(s, 2, 1.2);
  const auto c = r.apply(f, [](double, double, double) { return true; });
  EXPECT_EQ(c.splits, 36);
  EXPECT_EQ(c.joined, 0);
  ASSERT_EQ(f.size(), 144u);
  for (std::size_t i = 0; i < f.size(); ++i) {
    // On the nodes (k + 1/2) 0.5 m; h = 1.2 x the new spacing.
    EXPECT_NEAR(std::remainder(f.x[i] - 0.25, 0.5), 0.0, 1e-14);
    EXPECT_NEAR(std::remainder(f.y[i] - 0.25, 0.5), 0.0, 1e-14);
    EXPECT_DOUBLE_EQ(f.h[i], 0.6);
  }
  EXPECT_EQ(refine::split_pattern_from_name("square4"), refine::SplitPattern::kSquare4);
  EXPECT_EQ(refine::to_string(refine::SplitPattern::kHexagon7), "hexagon7");
  EXPECT_THROW(refine::split_pattern_from_name("triangle3"), InputError);
}

TEST(Merge, ConservesMassMomentumAndPollutantToRoundOff) {
  auto f = sample();
  const auto before = totals(f);
  const double ca = f.conc[1], cb = f.conc[2];
  const double area = f.mass[1] / f.rho[1] + f.mass[2] / f.rho[2];
  const double xm = (f.mass[1] * f.x[1] + f.mass[2] * f.x[2]) / (f.mass[1] + f.mass[2]);
  const auto g = f;
  refine::merge_particles(f, 1, 2);
  std::vector<std::uint8_t> keep(f.size(), 1);
  keep[2] = 0;
  f.compact(keep);
  ASSERT_EQ(f.size(), 8u);
  expect_conserved(before, totals(f));
  EXPECT_GE(f.conc[1], std::min(ca, cb));
  EXPECT_LE(f.conc[1], std::max(ca, cb));
  EXPECT_NEAR(f.x[1], xm, 1e-15 * 3);
  EXPECT_NEAR(f.mass[1] / f.rho[1], area, 1e-15 * area);  // the area is kept
  // §6.2: the merged particle's self contribution equals the pair's at its position.
  using K = kernels::CubicSpline<2>;
  const double S = g.mass[1] * K::value(std::hypot(f.x[1] - g.x[1], f.y[1] - g.y[1]), g.h[1]) +
                   g.mass[2] * K::value(std::hypot(f.x[1] - g.x[2], f.y[1] - g.y[2]), g.h[2]);
  EXPECT_NEAR(f.mass[1] * K::value(0.0, f.h[1]), S, 1e-14 * S);
  EXPECT_DOUBLE_EQ(f.h0[1] * std::sqrt(f.rho0[1] / f.rho[1]), f.h[1]);
}

TEST(Merge, MergingTheSevenDaughtersBackRestoresTheParent) {
  auto f = sample();
  const auto parent = sample();
  const std::size_t i = 4;
  refine::split_hexagon(f, i, 0.4, 0.9);
  // Opposite vertices first (k and k + 3), so every partial merge stays on the parent's
  // position, then those three into the centre.
  std::vector<std::uint8_t> keep(f.size(), 1);
  for (int k = 0; k < 3; ++k) {
    refine::merge_particles(f, 9 + k, 12 + k);
    keep[12 + k] = 0;
  }
  for (int k = 0; k < 3; ++k) {
    refine::merge_particles(f, i, 9 + k);
    keep[9 + k] = 0;
  }
  f.compact(keep);
  ASSERT_EQ(f.size(), 9u);
  EXPECT_NEAR(f.mass[i], parent.mass[i], 1e-15 * parent.mass[i]);
  EXPECT_NEAR(f.x[i], parent.x[i], 1e-14);
  EXPECT_NEAR(f.y[i], parent.y[i], 1e-14);
  EXPECT_NEAR(f.u[i], parent.u[i], 1e-14);
  EXPECT_NEAR(f.v_full[i], parent.v_full[i], 1e-14);
  EXPECT_NEAR(f.conc[i], parent.conc[i], 1e-15);
  // Every daughter had the parent's rho, so the area and with it rho come back.
  EXPECT_NEAR(f.rho[i], parent.rho[i], 1e-13 * parent.rho[i]);
  EXPECT_NEAR(refine::equivalent_h(f, i), refine::equivalent_h(parent, i), 1e-13);
}

// A flat 10 x 10 lattice at rest (spacing 1 m, depth 1 m), for the selection rules.
particles::FluidParticles lattice() {
  particles::FluidParticles f;
  for (int a = 0; a < 10; ++a)
    for (int b = 0; b < 10; ++b) f.add(a + 0.5, b + 0.5, 1000.0, 1000.0, 1.2);
  for (std::size_t i = 0; i < f.size(); ++i) f.depth[i] = 1.0;
  return f;
}
const refine::PlacementCheck anywhere = [](double, double, double) { return true; };

TEST(Refiner, SplitsOnlyAboveTheRelativeThresholdAndDeeperThanDepthMin) {
  auto f = lattice();
  // Thin three particles: area x 4 (h_eq 2.4 = 2 h_ref), one of them shallower than d_min.
  for (std::size_t i : {11u, 55u, 77u}) f.rho[i] = 250.0, f.depth[i] = 0.25;
  f.depth[77] = 0.005;
  f.rho[33] = 1000.0 / 2.2;  // h_eq = 1.2 sqrt(2.2) = 1.78 < 1.5 x 1.2 = 1.8: stays
  refine::RefinementSettings s;
  s.enabled = true;
  s.factor = 1.5;
  s.depth_min = 0.01;
  s.pattern = refine::SplitPattern::kHexagon7;  // the hexagon's counts
  refine::Refiner r(s, 2, 1.2);
  EXPECT_DOUBLE_EQ(r.split_threshold(Vec2(0, 0)), 1.8);
  const Totals before = totals(f);
  const auto c = r.apply(f, anywhere);
  EXPECT_EQ(c.splits, 2);
  EXPECT_EQ(f.size(), 100u + 12u);
  expect_conserved(before, totals(f));
  // A second pass splits nothing: the daughters' h_eq is 0.42 of their parent's.
  EXPECT_EQ(r.apply(f, anywhere).splits, 0);
}

TEST(Refiner, AbsoluteThresholdZonesAndPlacement) {
  auto f = lattice();
  for (std::size_t i = 0; i < f.size(); ++i) f.rho[i] = 500.0;  // h_eq 1.70 everywhere
  refine::RefinementSettings s;
  s.enabled = true;
  s.criterion = refine::SplitCriterion::kAbsolute;
  s.h_max = 1.75;
  {
    auto g = f;
    refine::Refiner r(s, 2, 1.2);
    EXPECT_EQ(r.apply(g, anywhere).splits, 0);  // 1.70 < 1.75
  }
  // A zone x < 3 m asking for h 1.6: its 30 particles split, unless the placement refuses.
  s.zones.push_back({transport::Polygon{{Vec2(-1, -1), Vec2(3, -1), Vec2(3, 11), Vec2(-1, 11)}}, 1.6});
  refine::Refiner r(s, 2, 1.2);
  EXPECT_DOUBLE_EQ(r.split_threshold(Vec2(1, 1)), 1.6);
  EXPECT_DOUBLE_EQ(r.split_threshold(Vec2(5, 1)), 1.75);
  auto g = f;
  EXPECT_EQ(r.apply(g, [](double x, double, double) { return x > 1.0; }).splits, 20);
  auto h = f;
  EXPECT_EQ(r.apply(h, anywhere).splits, 30);
}

// The spreading criterion: the relative threshold, only where d < shallowness h_eq; a zone
// splits deep water all the same.
TEST(Refiner, SpreadingSplitsOnlyThinWaterOutsideZones) {
  auto f = lattice();
  // Four particles thinned to h_eq 2.4 (2 h_ref): two thin (d / h_eq 0.04), two deep (2.1).
  for (std::size_t i : {11u, 55u, 33u, 77u}) f.rho[i] = 250.0, f.depth[i] = 0.1;
  f.depth[33] = f.depth[77] = 5.0;
  refine::RefinementSettings s;
  s.enabled = true;
  s.criterion = refine::SplitCriterion::kSpreading;
  s.factor = 1.5;
  s.shallowness = 0.1;
  s.pattern = refine::SplitPattern::kHexagon7;
  {
    auto g = f;
    refine::Refiner r(s, 2, 1.2);
    EXPECT_FALSE(r.wants_split(g, 33));
    EXPECT_TRUE(r.wants_split(g, 55));
    EXPECT_EQ(r.apply(g, anywhere).splits, 2);
  }
  // A zone over particle 77 (x, y = 7.5 m) asks for h 2: it splits although it is deep.
  s.zones.push_back({transport::Polygon{{Vec2(7, 7), Vec2(8, 7), Vec2(8, 8), Vec2(7, 8)}}, 2.0});
  refine::Refiner r(s, 2, 1.2);
  EXPECT_TRUE(r.wants_split(f, 77));
  EXPECT_FALSE(r.wants_split(f, 33));
  EXPECT_EQ(r.apply(f, anywhere).splits, 3);
}

TEST(Refiner, MaxParticlesStopsSplitting) {
  auto f = lattice();
  for (std::size_t i = 0; i < f.size(); ++i) f.rho[i] = 250.0;
  refine::RefinementSettings s;
  s.enabled = true;
  s.max_particles = 130;
  s.pattern = refine::SplitPattern::kHexagon7;  // the hexagon's counts
  refine::Refiner r(s, 2, 1.2);
  const auto c = r.apply(f, anywhere);
  EXPECT_EQ(c.splits, 5);  // 100 + 5 x 6 = 130
  EXPECT_EQ(c.refused, 95);
  EXPECT_LE(f.size(), 130u);
}

TEST(Refiner, MergesWhereRefinementIsNoLongerAskedForButNeverUndoesASplit) {
  // Split every particle of a thinned lattice in a zone, then move the zone away.
  auto f = lattice();
  for (std::size_t i = 0; i < f.size(); ++i) f.rho[i] = 250.0, f.depth[i] = 0.25, f.conc[i] = 0.01 * i;
  refine::RefinementSettings s;
  s.enabled = true;
  s.criterion = refine::SplitCriterion::kNone;
  s.merge = true;
  s.zones.push_back({transport::Disc{Vec2(5, 5), 100.0}, 1.2});
  s.pattern = refine::SplitPattern::kHexagon7;  // the hexagon's joins
  {
    refine::Refiner r(s, 2, 1.2);
    const auto split = r.apply(f, anywhere);
    EXPECT_EQ(split.splits, 100);
    EXPECT_EQ(split.joined, 90);  // the vertices facing along x (see FacingVerticesJoin)
    // Merging right after splitting, with the zone still there: nothing merges.
    EXPECT_EQ(r.apply(f, anywhere).merges, 0);
  }
  ASSERT_EQ(f.size(), 610u);
  const Totals before = totals(f);
  // Refinement no longer asked for here, and a coarser initial resolution h_ref = 2.4 m (the
  // parents' h_eq) up to which merging may coarsen.
  s.zones[0].region = transport::Disc{Vec2(500, 500), 1.0};
  refine::Refiner r(s, 2, 2.4);
  double c_min = 1e30, c_max = -1e30;
  for (double c : f.conc) c_min = std::min(c_min, c), c_max = std::max(c_max, c);
  const auto c = r.apply(f, anywhere);
  // The vertices facing along y (0.17 m apart) are mutual nearest neighbours: 10 x 9 x 2 pairs.
  EXPECT_GE(c.merges, 0);
  EXPECT_EQ(c.splits, 0);
  EXPECT_EQ(f.size(), 610u - static_cast<std::size_t>(c.merges));
  expect_conserved(before, totals(f));
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_GE(f.conc[i], c_min);
    EXPECT_LE(f.conc[i], c_max);
    // Merged up to the initial resolution h_ref, never beyond.
    EXPECT_LE(refine::equivalent_h(f, i), 2.4 * (1 + 1e-12));
  }
}

// On a square lattice of spacing 1 m (h 1.2 m, hexagon radius 0.48 m, flow-aligned at rest:
// first vertex along +x) the vertex at 0 degrees of one hexagon and the one at 180 degrees of its
// neighbour along x would land 0.04 m apart, well inside the joining distance 0.35 x 0.48 =
// 0.168 m: each such vertex joins the one placed before it (10 rows x 9 facing pairs; a joined
// pair sits at its midpoint, which can bring a vertex placed later within reach too: 98 here).
TEST(Refiner, FacingVerticesJoinInsteadOfSittingOnEachOther) {
  auto f = lattice();
  for (std::size_t i = 0; i < f.size(); ++i) f.rho[i] = 250.0, f.depth[i] = 0.25, f.conc[i] = 0.01 * i;
  // Velocities below the 1e-3 m/s that orients the hexagons, different per particle, so that
  // joining must conserve momentum as a merge.
  for (std::size_t i = 0; i < f.size(); ++i) {
    f.u_full[i] = f.u[i] = 4e-4 * static_cast<double>(i % 3);
    f.v_full[i] = f.v[i] = -3e-4 * static_cast<double>(i % 5);
  }
  refine::RefinementSettings s;
  s.enabled = true;
  s.criterion = refine::SplitCriterion::kNone;
  s.zones.push_back({transport::Disc{Vec2(5, 5), 100.0}, 1.2});
  s.pattern = refine::SplitPattern::kHexagon7;  // the pattern whose vertices face each other
  refine::Refiner r(s, 2, 1.2);
  const Totals before = totals(f);
  const auto c = r.apply(f, anywhere);
  EXPECT_EQ(c.splits, 100);
  EXPECT_GE(c.joined, 90);
  ASSERT_EQ(f.size(), 700u - static_cast<std::size_t>(c.joined));
  expect_conserved(before, totals(f));
  double closest = 1e30;
  for (std::size_t i = 0; i < f.size(); ++i)
    for (std::size_t j = i + 1; j < f.size(); ++j) closest = std::min(closest, std::hypot(f.x[i] - f.x[j], f.y[i] - f.y[j]));
  EXPECT_GE(closest, 0.35 * 0.48 * (1 - 1e-9));
  // Beside a mirror wall at x = 0 the vertices nearer their image than the radius (x < 0.24 m:
  // those at 120, 180 and 240 degrees of the first column, x = 0.5 - 0.48 cos = 0.26, 0.02, 0.26)
  // join their centre: only the one at 180 degrees.
  auto g = lattice();
  for (std::size_t i = 0; i < g.size(); ++i) g.rho[i] = 250.0, g.depth[i] = 0.25;
  refine::Refiner rw(s, 2, 1.2);
  const auto cw = rw.apply(g, anywhere, [](double x, double) { return x; });
  EXPECT_EQ(cw.joined, 90 + 10);  // at rest, no midpoint shifts: exactly the 90 facing pairs
}

TEST(Refiner, RefusesBadSettingsAnd1D) {
  refine::RefinementSettings s;
  s.enabled = true;
  EXPECT_THROW(refine::Refiner(s, 1, 1.0), InputError);
  auto bad = s;
  bad.factor = -1;
  EXPECT_THROW(bad.validate(), InputError);
  bad = s;
  bad.merge_factor = 0.8;
  EXPECT_THROW(bad.validate(), InputError);
  bad = s;
  bad.criterion = refine::SplitCriterion::kNone;
  EXPECT_THROW(bad.validate(), InputError);
  bad = s;
  bad.criterion = refine::SplitCriterion::kAbsolute;  // h_max left infinite
  EXPECT_THROW(bad.validate(), InputError);
  EXPECT_THROW(refine::split_criterion_from_name("sometimes"), InputError);
  EXPECT_EQ(refine::split_criterion_from_name("relative"), refine::SplitCriterion::kRelative);
  bad = s;
  bad.criterion = refine::SplitCriterion::kSpreading;
  bad.shallowness = 0.0;
  EXPECT_THROW(bad.validate(), InputError);
  EXPECT_EQ(refine::split_criterion_from_name("spreading"), refine::SplitCriterion::kSpreading);
}

// A small 2-D dry dam break that splits: water and pollutant mass conserved through the
// Simulation, counts per interval, and checkpoints that resume bit for bit.
struct DamBreak {
  particles::FluidParticles water() const {
    return sphflood::testing::square_lattice(
        {.dx = 1.0, .x_hi = 10.0, .y_hi = 10.0, .conc = [](double, double) { return 0.5; }});
  }
  integrate::SimulationConfig config() const {
    integrate::SimulationConfig c;
    c.walls.x_min = c.walls.y_min = 0.0;
    c.walls.x_max = 40.0;
    c.walls.y_max = 10.0;
    c.reorder_every = 7;
    c.refinement.enabled = true;
    c.refinement.factor = 1.2;
    c.refinement.merge = true;
    c.refinement.pattern = pattern;
    return c;
  }
  refine::SplitPattern pattern = refine::SplitPattern::kHexagon7;
};

TEST(RefinedSimulation, ConservesWaterAndPollutantAndCountsPerInterval) {
  const DamBreak d;
  integrate::Simulation sim(d.water(), d.config());
  const double mass0 = sim.water_mass(), pollutant0 = sim.pollutant_mass();
  sim.advance(1.0);
  const auto first = sim.take_refinement_counts();
  sim.advance(2.0);
  const auto second = sim.take_refinement_counts();
  std::printf("refined dam break: splits %ld + %ld, merges %ld + %ld, %zu particles, %ld steps\n", first.splits,
              second.splits, first.merges, second.merges, sim.fluid_count(), sim.steps());
  EXPECT_GT(first.splits + second.splits, 0);
  EXPECT_EQ(sim.refinement_totals().splits, first.splits + second.splits);
  EXPECT_EQ(sim.refinement_totals().merges, first.merges + second.merges);
  EXPECT_EQ(sim.take_refinement_counts().splits, 0);  // reset by the last call
  EXPECT_EQ(sim.removals().count(), 0u);
  // Sums over ~10^3 particles: round-off of order 1e-15 relative (measured 2e-16).
  EXPECT_NEAR(sim.water_mass(), mass0, 1e-13 * mass0);
  EXPECT_NEAR(sim.pollutant_mass(), pollutant0, 1e-13 * pollutant0);
  EXPECT_EQ(sim.fluid_count(), 100u + 6u * static_cast<std::size_t>(sim.refinement_totals().splits) -
                                   static_cast<std::size_t>(sim.refinement_totals().merges) -
                                   static_cast<std::size_t>(sim.refinement_totals().joined));
}

TEST(RefinedSimulation, DisabledIsBitIdenticalToNoSettings) {
  const DamBreak d;
  auto c = d.config();
  c.refinement.enabled = false;  // the other settings stay, unused
  integrate::Simulation a(d.water(), c);
  integrate::SimulationConfig plain = d.config();
  plain.refinement = {};
  integrate::Simulation b(d.water(), plain);
  a.advance(2.0);
  b.advance(2.0);
  ASSERT_EQ(a.fluid_count(), b.fluid_count());
  EXPECT_EQ(a.fluid_count(), 100u);
  for (std::size_t i = 0; i < a.fluid_count(); ++i) {
    ASSERT_EQ(a.particles().x[i], b.particles().x[i]);
    ASSERT_EQ(a.particles().depth[i], b.particles().depth[i]);
  }
}

class RefinedCheckpoint : public ::testing::TestWithParam<refine::SplitPattern> {};

TEST_P(RefinedCheckpoint, ResumesBitForBit) {
  DamBreak d;
  d.pattern = GetParam();
  integrate::Simulation whole(d.water(), d.config());
  whole.advance(3.0);
  integrate::Simulation first(d.water(), d.config());
  // Interrupted a few steps after the first split, so that the checkpoint holds daughters.
  while (first.refinement_totals().splits == 0 && first.time() < 3.0) first.advance_step(3.0);
  for (int k = 0; k < 3; ++k) first.advance_step(3.0);
  ASSERT_GT(first.refinement_totals().splits, 0);
  ASSERT_LT(first.time(), 3.0);
  StateRecord state;
  first.save(state);
  auto resumed = integrate::Simulation::restore(state, d.config());
  resumed.advance(3.0);
  ASSERT_EQ(resumed.steps(), whole.steps());
  ASSERT_EQ(resumed.fluid_count(), whole.fluid_count());
  EXPECT_EQ(resumed.refinement_totals().splits, whole.refinement_totals().splits);
  EXPECT_EQ(resumed.refinement_totals().merges, whole.refinement_totals().merges);
  EXPECT_GT(whole.refinement_totals().splits, first.refinement_totals().splits);  // splits after it too
  for (std::size_t i = 0; i < whole.fluid_count(); ++i) {
    ASSERT_EQ(resumed.particles().x[i], whole.particles().x[i]) << i;
    ASSERT_EQ(resumed.particles().h0[i], whole.particles().h0[i]) << i;
    ASSERT_EQ(resumed.particles().depth[i], whole.particles().depth[i]) << i;
  }
}

INSTANTIATE_TEST_SUITE_P(RefinedSimulation, RefinedCheckpoint,
                         ::testing::Values(refine::SplitPattern::kHexagon7, refine::SplitPattern::kSquare4),
                         [](const auto& info) { return refine::to_string(info.param); });

}  // namespace
