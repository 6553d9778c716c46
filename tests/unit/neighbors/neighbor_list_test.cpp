// Neighbour lists against an O(N^2) brute force: uniform, clustered, factor-50 h, 1-D, edge cases.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include "sphflood/core/error.hpp"
#include "sphflood/neighbors/cell_grid.hpp"
#include "sphflood/neighbors/neighbor_list.hpp"
#include "support/particle_sets.hpp"

namespace {

using sphflood::InputError;
using sphflood::neighbors::CellGrid;
using sphflood::neighbors::Index;
using sphflood::neighbors::NeighborCriterion;
using sphflood::neighbors::NeighborList;

constexpr NeighborCriterion kSymmetric = NeighborCriterion::kSymmetric;
constexpr NeighborCriterion kGather = NeighborCriterion::kGather;

using Set = sphflood::testing::PointSet;

// Reference: every ordered pair, the documented criterion written out independently.
std::vector<std::vector<Index>> brute_force(const Set& s, NeighborCriterion criterion) {
  const std::size_t n = s.x.size();
  std::vector<std::vector<Index>> lists(n);
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = 0; j < n; ++j) {
      if (i == j) continue;
      const double dx = s.x[i] - s.x[j];
      double r2 = dx * dx;
      if (s.dim == 2) {
        const double dy = s.y[i] - s.y[j];
        r2 += dy * dy;
      }
      const double radius =
          criterion == kSymmetric ? 2.0 * std::max(s.h[i], s.h[j]) : 2.0 * s.h[i];
      if (r2 < radius * radius) lists[i].push_back(static_cast<Index>(j));
    }
  return lists;
}

void build(const Set& s, NeighborCriterion criterion, CellGrid& grid, NeighborList& list) {
  grid.build(s.x, s.y, s.h, s.dim);
  list.build(grid, criterion);
}

// The pair sets must be identical, list by list (both sides ascending, so equal vectors).
::testing::AssertionResult matches(const Set& s, NeighborCriterion criterion,
                                   const std::vector<std::vector<Index>>& expected) {
  CellGrid grid;
  NeighborList list;
  build(s, criterion, grid, list);
  if (list.particle_count() != s.x.size())
    return ::testing::AssertionFailure() << "particle count " << list.particle_count();
  std::size_t entries = 0, max_neighbors = 0, wrong = 0;
  std::ostringstream first;
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const auto got = list.neighbors(i);
    entries += expected[i].size();
    max_neighbors = std::max(max_neighbors, expected[i].size());
    if (!std::equal(got.begin(), got.end(), expected[i].begin(), expected[i].end())) {
      if (wrong++ == 0)
        first << "particle " << i << " (h = " << s.h[i] << "): " << got.size()
              << " neighbours, brute force " << expected[i].size();
    }
  }
  if (wrong > 0)
    return ::testing::AssertionFailure() << wrong << " lists differ; first: " << first.str();
  if (list.entry_count() != entries || list.indices().size() != entries)
    return ::testing::AssertionFailure() << "entry count " << list.entry_count() << " vs "
                                         << entries;
  if (list.max_neighbors() != max_neighbors)
    return ::testing::AssertionFailure() << "max_neighbors " << list.max_neighbors() << " vs "
                                         << max_neighbors;
  return ::testing::AssertionSuccess() << entries << " entries";
}

::testing::AssertionResult matches_brute_force(const Set& s, NeighborCriterion criterion) {
  return matches(s, criterion, brute_force(s, criterion));
}

// Checks both criteria and that the sets are not trivially empty.
void expect_both_criteria_match(const Set& s, std::size_t min_entries) {
  for (NeighborCriterion c : {kSymmetric, kGather}) {
    SCOPED_TRACE(sphflood::neighbors::to_string(c));
    const auto expected = brute_force(s, c);
    EXPECT_TRUE(matches(s, c, expected));
    std::size_t entries = 0;
    for (const auto& l : expected) entries += l.size();
    EXPECT_GE(entries, min_entries) << "test set too sparse to mean anything";
  }
}

// n particles uniform on [lo, hi)^2 with h uniform on [h_lo, h_hi).
Set uniform_2d(std::size_t n, double lo, double hi, double h_lo, double h_hi, unsigned seed) {
  return sphflood::testing::random_point_set(n, lo, hi, h_lo, h_hi, seed);
}

// Smoothing lengths log-uniform over [0.5, 1.5] m for most particles and over [0.5, 25] m
// (factor 50) for every 50th, plus one particle of h = 25 m near a corner, the way a front
// particle's h grows in a spreading flood. About 20 neighbours for a typical particle.
Set variable_h_factor_50(std::size_t n, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-25.0, 25.0), unit(0.0, 1.0);
  Set s;
  for (std::size_t i = 0; i < n; ++i) {
    s.x.push_back(pos(rng));
    s.y.push_back(pos(rng));
    const double top = i % 50 == 0 ? std::log(50.0) : std::log(3.0);
    s.h.push_back(0.5 * std::exp(top * unit(rng)));
  }
  s.x[n / 2] = -24.0;
  s.y[n / 2] = -23.5;
  s.h[n / 2] = 25.0;
  return s;
}

TEST(NeighborList, UniformRandom2D) {
  expect_both_criteria_match(uniform_2d(2000, 0.0, 40.0, 0.8, 1.2, 11), 20000);
}

TEST(NeighborList, UniformRandom2DConstantH) {
  Set s = uniform_2d(2000, 0.0, 40.0, 1.0, 1.0, 12);
  std::fill(s.h.begin(), s.h.end(), 1.0);
  expect_both_criteria_match(s, 20000);
}

TEST(NeighborList, GaussianClusters2D) {
  // Four clusters of different widths (and h following the local spacing) over a sparse
  // uniform background, so cells range from empty to crowded.
  std::mt19937_64 rng(13);
  const double centre[4][2] = {{0.0, 0.0}, {25.0, 5.0}, {10.0, 30.0}, {-15.0, 20.0}};
  const double sigma[4] = {1.0, 3.0, 0.5, 6.0};
  Set s;
  for (int c = 0; c < 4; ++c) {
    std::normal_distribution<double> gx(centre[c][0], sigma[c]), gy(centre[c][1], sigma[c]);
    std::uniform_real_distribution<double> jitter(0.8, 1.2);
    for (int k = 0; k < 600; ++k) {
      s.x.push_back(gx(rng));
      s.y.push_back(gy(rng));
      s.h.push_back(0.1 * sigma[c] * jitter(rng));
    }
  }
  std::uniform_real_distribution<double> pos(-30.0, 40.0), len(0.5, 2.0);
  for (int k = 0; k < 300; ++k) {
    s.x.push_back(pos(rng));
    s.y.push_back(pos(rng));
    s.h.push_back(len(rng));
  }
  expect_both_criteria_match(s, 15000);
}

TEST(NeighborList, VariableHFactor50WithOneHugeParticle) {
  const Set s = variable_h_factor_50(4000, 14);
  const auto [lo, hi] = std::minmax_element(s.h.begin(), s.h.end());
  ASSERT_GT(*hi / *lo, 49.0);
  expect_both_criteria_match(s, 60000);

  // In symmetric mode the huge particle is a neighbour of everyone within 50 m of it (most of
  // the set, not all: the far corner is 68 m away).
  CellGrid grid;
  NeighborList list;
  build(s, kSymmetric, grid, list);
  const std::size_t huge = s.x.size() / 2;
  std::size_t within = 0;
  for (std::size_t j = 0; j < s.x.size(); ++j) {
    const double r = std::hypot(s.x[j] - s.x[huge], s.y[j] - s.y[huge]);
    if (j == huge || r >= 49.999) continue;
    ++within;
    const auto nj = list.neighbors(j);
    EXPECT_TRUE(std::binary_search(nj.begin(), nj.end(), static_cast<Index>(huge))) << j;
  }
  EXPECT_GT(within, 2000u);
  EXPECT_LT(within, s.x.size() - 100);
  EXPECT_GE(list.neighbors(huge).size(), within);
  // Pitfall 7: the cell size follows the median h (about 0.87 m), not the 25 m maximum.
  EXPECT_LT(grid.cell_size(), 2.0);
  EXPECT_GT(grid.cell_count(), 500u);
}

TEST(NeighborList, OneHugeParticleCoveringEverything) {
  Set s = uniform_2d(400, -5.0, 5.0, 0.1, 0.2, 15);
  s.h[123] = 100.0;
  expect_both_criteria_match(s, 800);
  CellGrid grid;
  NeighborList sym, gather;
  build(s, kSymmetric, grid, sym);
  gather.build(grid, kGather);
  EXPECT_EQ(sym.neighbors(123).size(), 399u);
  EXPECT_EQ(gather.neighbors(123).size(), 399u);
  for (std::size_t j = 0; j < 400; ++j) {
    if (j == 123) continue;
    const auto nj = sym.neighbors(j);
    EXPECT_TRUE(std::binary_search(nj.begin(), nj.end(), Index{123})) << j;
  }
}

TEST(NeighborList, OneDimensional) {
  std::mt19937_64 rng(16);
  Set uniform{{}, {}, {}, 1};
  std::uniform_real_distribution<double> pos(-100.0, 100.0), unit(0.0, 1.0);
  for (int k = 0; k < 3000; ++k) {
    uniform.x.push_back(pos(rng));
    uniform.h.push_back(0.05 * std::exp(std::log(50.0) * unit(rng) * unit(rng)));
  }
  {
    SCOPED_TRACE("uniform, h over a factor 50");
    expect_both_criteria_match(uniform, 3000);
  }

  Set clustered{{}, {}, {}, 1};
  for (int c = 0; c < 3; ++c) {
    std::normal_distribution<double> g(-40.0 + 40.0 * c, 0.5 + 2.0 * c);
    for (int k = 0; k < 700; ++k) {
      clustered.x.push_back(g(rng));
      clustered.h.push_back(0.002 * (1 + c) * (1.0 + unit(rng)));
    }
  }
  clustered.h[5] = 30.0;  // one huge h
  {
    SCOPED_TRACE("three clusters");
    expect_both_criteria_match(clustered, 3000);
  }

  // A y array passed in 1-D must be ignored.
  Set with_y = uniform;
  for (std::size_t i = 0; i < with_y.x.size(); ++i) with_y.y.push_back(1e3 * unit(rng));
  CellGrid grid_a, grid_b;
  NeighborList a, b;
  build(uniform, kSymmetric, grid_a, a);
  build(with_y, kSymmetric, grid_b, b);
  EXPECT_TRUE(std::equal(a.indices().begin(), a.indices().end(), b.indices().begin(),
                         b.indices().end()));
}

TEST(NeighborList, EmptySingleAndPair) {
  CellGrid grid;
  NeighborList list;
  EXPECT_EQ(list.particle_count(), 0u);
  build(Set{}, kSymmetric, grid, list);
  EXPECT_EQ(list.particle_count(), 0u);
  EXPECT_EQ(list.entry_count(), 0u);
  ASSERT_EQ(list.offsets().size(), 1u);

  build(Set{{3.0}, {-1.0}, {0.5}, 2}, kSymmetric, grid, list);
  ASSERT_EQ(list.particle_count(), 1u);
  EXPECT_TRUE(list.neighbors(0).empty());
  EXPECT_EQ(list.max_neighbors(), 0u);

  // Exactly 2h apart is outside (strict inequality); a hair closer is inside.
  build(Set{{0.0, 1.0}, {}, {0.5, 0.5}, 1}, kSymmetric, grid, list);
  EXPECT_EQ(list.entry_count(), 0u);
  build(Set{{0.0, std::nextafter(1.0, 0.0)}, {}, {0.5, 0.5}, 1}, kSymmetric, grid, list);
  ASSERT_EQ(list.entry_count(), 2u);
  EXPECT_EQ(list.neighbors(0)[0], 1u);
  EXPECT_EQ(list.neighbors(1)[0], 0u);

  // Unequal h: symmetric keeps both directions, gather only the one whose support reaches.
  const Set pair{{0.0, 1.5}, {0.0, 0.0}, {0.2, 1.0}, 2};
  build(pair, kSymmetric, grid, list);
  EXPECT_EQ(list.neighbors(0).size(), 1u);
  EXPECT_EQ(list.neighbors(1).size(), 1u);
  list.build(grid, kGather);
  EXPECT_EQ(list.criterion(), kGather);
  EXPECT_TRUE(list.neighbors(0).empty());
  EXPECT_EQ(list.neighbors(1).size(), 1u);
}

TEST(NeighborList, ParticlesOnCellBoundaries) {
  // Lattice of spacing 0.5 with median h = 0.5: cell size 1, so every other lattice line is a
  // cell boundary and many pair distances (0.5, 1, sqrt(1.25), ...) equal 2h exactly. All
  // coordinates and squared distances are exact in binary.
  Set s;
  for (int a = -8; a <= 8; ++a)
    for (int b = -6; b <= 6; ++b) {
      s.x.push_back(0.5 * a);
      s.y.push_back(0.5 * b - 2.0);
      s.h.push_back((a + b) % 5 == 0 ? 0.25 : (a * b) % 7 == 3 ? 0.75 : 0.5);
    }
  CellGrid grid;
  grid.build(s.x, s.y, s.h, 2);
  ASSERT_EQ(grid.cell_size(), 1.0);
  ASSERT_EQ(grid.origin_x(), -4.0);
  expect_both_criteria_match(s, 1000);

  Set line{{}, {}, {}, 1};
  for (int a = -20; a <= 20; ++a) {
    line.x.push_back(0.25 * a - 7.0);
    line.h.push_back(a % 3 == 0 ? 0.25 : a % 7 == 0 ? 1.0 : 0.125);
  }
  expect_both_criteria_match(line, 40);
}

TEST(NeighborList, NegativeAndOffsetCoordinates) {
  // Far from the origin and entirely negative, as local coordinates of a DEM corner can be.
  Set s = uniform_2d(2500, -12345.0, -12315.0, 0.4, 0.9, 17);
  expect_both_criteria_match(s, 25000);
}

TEST(NeighborList, DuplicatePositionsAreMutualNeighbours) {
  Set s = uniform_2d(300, 0.0, 10.0, 0.2, 0.3, 18);
  for (int k = 0; k < 5; ++k) {
    s.x.push_back(4.0);
    s.y.push_back(4.0);
    s.h.push_back(0.01 * (k + 1));
  }
  EXPECT_TRUE(matches_brute_force(s, kSymmetric));
  EXPECT_TRUE(matches_brute_force(s, kGather));
  CellGrid grid;
  NeighborList list;
  build(s, kGather, grid, list);
  for (std::size_t i = 300; i < 305; ++i) EXPECT_GE(list.neighbors(i).size(), 4u);
}

TEST(NeighborList, FarOutlierWithCoarsenedGrid) {
  Set s = uniform_2d(800, 0.0, 20.0, 0.3, 0.5, 19);
  s.x.push_back(5e6);
  s.y.push_back(-5e6);
  s.h.push_back(0.4);
  s.x.push_back(5e6 + 0.5);
  s.y.push_back(-5e6);
  s.h.push_back(0.4);
  expect_both_criteria_match(s, 2000);
}

TEST(NeighborList, IdenticalForAnyThreadCount) {
  const Set s = variable_h_factor_50(3000, 20);
  const int saved = omp_get_max_threads();
  for (NeighborCriterion c : {kSymmetric, kGather}) {
    CellGrid grid;
    NeighborList list;
    omp_set_num_threads(1);
    build(s, c, grid, list);
    const std::vector<std::size_t> offsets(list.offsets().begin(), list.offsets().end());
    const std::vector<Index> indices(list.indices().begin(), list.indices().end());
    for (int threads : {2, 3}) {
      omp_set_num_threads(threads);
      NeighborList other;
      CellGrid other_grid;
      build(s, c, other_grid, other);
      EXPECT_TRUE(std::equal(offsets.begin(), offsets.end(), other.offsets().begin(),
                             other.offsets().end()))
          << threads << " threads";
      EXPECT_TRUE(std::equal(indices.begin(), indices.end(), other.indices().begin(),
                             other.indices().end()))
          << threads << " threads";
    }
    EXPECT_GT(indices.size(), 10000u);
  }
  omp_set_num_threads(saved);
}

TEST(NeighborList, RebuildReusesStorage) {
  const Set s = uniform_2d(1000, 0.0, 20.0, 0.3, 0.5, 21);
  CellGrid grid;
  NeighborList list;
  build(s, kSymmetric, grid, list);
  const std::size_t* offsets = list.offsets().data();
  const Index* indices = list.indices().data();
  const std::size_t entries = list.entry_count();

  // Same particles (a later Newton-Raphson-free step with nothing moved): no reallocation.
  build(s, kSymmetric, grid, list);
  EXPECT_EQ(list.offsets().data(), offsets);
  EXPECT_EQ(list.indices().data(), indices);
  EXPECT_EQ(list.entry_count(), entries);

  // Fewer particles: storage kept and the result still exact.
  Set fewer = s;
  fewer.x.resize(700);
  fewer.y.resize(700);
  fewer.h.resize(700);
  build(fewer, kSymmetric, grid, list);
  EXPECT_EQ(list.offsets().data(), offsets);
  EXPECT_EQ(list.indices().data(), indices);
  EXPECT_EQ(list.particle_count(), 700u);
  const auto expected = brute_force(fewer, kSymmetric);
  for (std::size_t i = 0; i < 700; ++i) {
    const auto got = list.neighbors(i);
    ASSERT_TRUE(std::equal(got.begin(), got.end(), expected[i].begin(), expected[i].end())) << i;
  }
}

TEST(NeighborList, CriterionNames) {
  using sphflood::neighbors::neighbor_criterion_from_name;
  EXPECT_EQ(neighbor_criterion_from_name("symmetric"), kSymmetric);
  EXPECT_EQ(neighbor_criterion_from_name("gather"), kGather);
  EXPECT_EQ(sphflood::neighbors::to_string(kSymmetric), "symmetric");
  EXPECT_EQ(sphflood::neighbors::to_string(kGather), "gather");
  EXPECT_THROW(neighbor_criterion_from_name("scatter"), InputError);
  EXPECT_EQ(sphflood::neighbors::pair_radius(kSymmetric, 0.5, 2.0), 4.0);
  EXPECT_EQ(sphflood::neighbors::pair_radius(kGather, 0.5, 2.0), 1.0);
}

}  // namespace
