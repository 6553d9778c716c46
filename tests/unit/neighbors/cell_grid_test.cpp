// Cell grid: counting-sort invariants, cell size from the h quantile, boundaries, bad input.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "sphflood/core/error.hpp"
#include "sphflood/neighbors/cell_grid.hpp"
#include "support/particle_sets.hpp"

namespace {

using sphflood::InputError;
using sphflood::neighbors::CellGrid;
using sphflood::neighbors::CellGridOptions;
using sphflood::neighbors::Index;

using Set = sphflood::testing::PointSet;
using sphflood::testing::random_point_set;

// Everything the counting sort promises, checked from the outside.
void expect_consistent(const CellGrid& grid, const Set& s) {
  const std::size_t n = s.x.size();
  ASSERT_EQ(grid.particle_count(), n);
  ASSERT_EQ(grid.cell_start().size(), grid.cell_count() + 1);
  EXPECT_EQ(grid.cell_start().front(), 0u);
  EXPECT_EQ(grid.cell_start().back(), n);

  std::vector<bool> seen(n, false);
  for (Index i : grid.order()) {
    ASSERT_LT(i, n);
    EXPECT_FALSE(seen[i]) << "index " << i << " twice in the order";
    seen[i] = true;
  }
  for (std::size_t c = 0; c < grid.cell_count(); ++c) {
    ASSERT_LE(grid.cell_start()[c], grid.cell_start()[c + 1]);
    for (Index k = grid.cell_start()[c]; k < grid.cell_start()[c + 1]; ++k) {
      const Index i = grid.order()[k];
      const int cy = grid.dim() == 2 ? grid.cell_y(s.y[i]) : 0;
      EXPECT_EQ(grid.cell_index(grid.cell_x(s.x[i]), cy), c) << "particle " << i;
      EXPECT_EQ(grid.sorted_cell()[k], c);
      EXPECT_EQ(grid.sorted_x()[k], s.x[i]);
      EXPECT_EQ(grid.sorted_h()[k], s.h[i]);
      if (grid.dim() == 2) {
        EXPECT_EQ(grid.sorted_y()[k], s.y[i]);
      }
      // Stable sort: ascending original index within a cell.
      if (k > grid.cell_start()[c]) {
        EXPECT_LT(grid.order()[k - 1], i);
      }
    }
  }
  // Every particle lies inside its cell (half-open cells, the last one closed by the clamp).
  for (std::size_t i = 0; i < n; ++i) {
    const double u = (s.x[i] - grid.origin_x()) / grid.cell_size();
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, grid.cells_x() + 1e-9);
  }
}

TEST(CellGrid, CountingSortInvariants2D) {
  const Set s = random_point_set(3000, -20.0, 35.0, 0.3, 0.9, 1);
  CellGrid grid;
  grid.build(s.x, s.y, s.h, 2);
  expect_consistent(grid, s);
  EXPECT_EQ(grid.origin_x(), *std::min_element(s.x.begin(), s.x.end()));
  EXPECT_EQ(grid.origin_y(), *std::min_element(s.y.begin(), s.y.end()));
  EXPECT_GT(grid.cell_count(), 100u);
}

TEST(CellGrid, CountingSortInvariants1D) {
  Set s = random_point_set(2000, -5.0, 7.0, 0.01, 0.05, 2);
  CellGrid grid;
  grid.build(s.x, {}, s.h, 1);
  EXPECT_EQ(grid.cells_y(), 1);
  EXPECT_TRUE(grid.sorted_y().empty());
  expect_consistent(grid, s);

  // A y array in 1-D is ignored: same permutation as without it.
  const std::vector<Index> order(grid.order().begin(), grid.order().end());
  grid.build(s.x, s.y, s.h, 1);
  EXPECT_TRUE(std::equal(order.begin(), order.end(), grid.order().begin()));
}

// Formulation §10 pitfall 7: one huge h must not set the cell size.
TEST(CellGrid, CellSizeFromMedianNotMax) {
  Set s = random_point_set(1001, 0.0, 100.0, 1.0, 1.0, 3);
  for (std::size_t i = 0; i < s.h.size(); ++i) s.h[i] = 1.0 + 0.001 * static_cast<double>(i);
  s.h[17] = 500.0;
  std::vector<double> sorted = s.h;
  std::sort(sorted.begin(), sorted.end());
  CellGrid grid;
  grid.build(s.x, s.y, s.h, 2);
  EXPECT_EQ(grid.reference_h(), sorted[500]);
  EXPECT_EQ(grid.cell_size(), 2.0 * sorted[500]);

  CellGridOptions max_h;
  max_h.h_quantile = 1.0;
  grid.build(s.x, s.y, s.h, 2, max_h);
  EXPECT_EQ(grid.cell_size(), 1000.0);
  EXPECT_EQ(grid.cell_count(), 1u);
}

TEST(CellGrid, GridSpansBoundingBoxWithHalfOpenCells) {
  // h = 0.5 gives s = 1; points on integers sit exactly on cell boundaries.
  const Set s{{-3.0, -2.0, 0.0, 1.0, 2.0}, {-1.0, 0.0, 0.0, 0.0, 1.0}, std::vector<double>(5, 0.5)};
  CellGrid grid;
  grid.build(s.x, s.y, s.h, 2);
  EXPECT_EQ(grid.cell_size(), 1.0);
  EXPECT_EQ(grid.origin_x(), -3.0);
  EXPECT_EQ(grid.origin_y(), -1.0);
  EXPECT_EQ(grid.cells_x(), 6);  // x = 2 starts cell 5
  EXPECT_EQ(grid.cells_y(), 3);
  EXPECT_EQ(grid.cell_x(-2.0), 1);
  EXPECT_EQ(grid.cell_x(std::nextafter(-2.0, -3.0)), 0);
  EXPECT_EQ(grid.cell_x(1.0), 4);
  EXPECT_EQ(grid.cell_x(-100.0), 0);  // clamped
  EXPECT_EQ(grid.cell_x(100.0), 5);
  EXPECT_EQ(grid.cell_y(0.0), 1);
  EXPECT_EQ(grid.cell_x(std::numeric_limits<double>::quiet_NaN()), 0);
  expect_consistent(grid, s);
}

TEST(CellGrid, EmptyAndSingle) {
  CellGrid grid;
  EXPECT_EQ(grid.particle_count(), 0u);
  EXPECT_EQ(grid.cell_start().size(), 2u);
  grid.build({}, {}, {}, 2);
  EXPECT_EQ(grid.particle_count(), 0u);
  EXPECT_EQ(grid.cell_count(), 1u);
  EXPECT_EQ(grid.cell_start()[1], 0u);

  const std::vector<double> x{4.0}, y{-2.0}, h{0.1};
  grid.build(x, y, h, 2);
  EXPECT_EQ(grid.cell_count(), 1u);
  EXPECT_EQ(grid.order()[0], 0u);
  EXPECT_EQ(grid.cell_start()[1], 1u);
}

TEST(CellGrid, SparseSetIsCoarsenedToTheCellBudget) {
  // Two particles 1e7 m apart with h = 1 mm would need 1e20 cells at s = 2h.
  const std::vector<double> x{0.0, 1e7, 3.0}, y{0.0, -1e7, 0.0}, h{1e-3, 1e-3, 1e-3};
  CellGrid grid;
  grid.build(x, y, h, 2);
  EXPECT_LE(grid.cell_count(), 16u * 3u + 1024u);
  EXPECT_GT(grid.cell_size(), 2e-3);
  EXPECT_EQ(grid.reference_h(), 1e-3);
  expect_consistent(grid, Set{x, y, h});
}

TEST(CellGrid, RebuildReusesStorage) {
  const Set s = random_point_set(500, 0.0, 10.0, 0.2, 0.3, 4);
  CellGrid grid;
  grid.build(s.x, s.y, s.h, 2);
  const Index* order = grid.order().data();
  const Index* start = grid.cell_start().data();
  grid.build(s.x, s.y, s.h, 2);
  EXPECT_EQ(grid.order().data(), order);
  EXPECT_EQ(grid.cell_start().data(), start);
}

TEST(CellGrid, RejectsBadInput) {
  const std::vector<double> x{0.0, 1.0}, y{0.0, 1.0}, h{0.5, 0.5};
  const std::vector<double> short_y{0.0};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  CellGrid grid;
  EXPECT_THROW(grid.build(x, y, h, 3), InputError);
  EXPECT_THROW(grid.build(x, y, h, 0), InputError);
  EXPECT_THROW(grid.build(x, short_y, h, 2), InputError);
  EXPECT_THROW(grid.build(x, short_y, h, 1), InputError);
  EXPECT_THROW(grid.build(x, y, std::vector<double>{0.5}, 2), InputError);
  EXPECT_THROW(grid.build(x, y, std::vector<double>{0.5, 0.0}, 2), InputError);
  EXPECT_THROW(grid.build(x, y, std::vector<double>{-0.5, 0.5}, 2), InputError);
  EXPECT_THROW(grid.build(x, y, std::vector<double>{0.5, inf}, 2), InputError);
  EXPECT_THROW(grid.build(x, y, std::vector<double>{nan, 0.5}, 2), InputError);
  EXPECT_THROW(grid.build(std::vector<double>{0.0, nan}, y, h, 2), InputError);
  EXPECT_THROW(grid.build(x, std::vector<double>{inf, 0.0}, h, 2), InputError);
  EXPECT_THROW(grid.build(std::vector<double>{-1e308, 1e308}, y, h, 2), InputError);
  CellGridOptions bad;
  bad.h_quantile = 1.5;
  EXPECT_THROW(grid.build(x, y, h, 2, bad), InputError);
  bad.h_quantile = 0.5;
  bad.max_cells_per_particle = 0.0;
  EXPECT_THROW(grid.build(x, y, h, 2, bad), InputError);
  // NaN y is fine in 1-D: y is not read.
  EXPECT_NO_THROW(grid.build(x, std::vector<double>{nan, nan}, h, 1));
}

}  // namespace
