// Level fill: expected cells on simple geometries, dams (edge, centre line, diagonal), nodata, errors.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cmath>
#include <functional>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/setup/initial_water.hpp"
#include "support/basins.hpp"
#include "support/input_errors.hpp"

namespace {

using namespace sphflood;
using setup::Segment;
using setup::WaterGrid;
using sphflood::testing::input_error_of;

// The basin of support/basins.hpp with the map frame shifted to UTM-like coordinates, so that
// messages must convert.
terrain::Dem basin() {
  terrain::Dem dem = sphflood::testing::basin_dem();
  dem.geo.geotransform[0] = 500000.0;
  dem.geo.geotransform[3] = 4400300.0;
  dem.geo.set_origin_lower_left();
  return dem;
}

bool in_basin(const Vec2& c) { return c.x() > 50 && c.x() < 350 && c.y() > 50 && c.y() < 250; }

// Side of the line through the dam: > 0 left, < 0 right, 0 on it (exact for these coordinates).
double side(const Segment& dam, const Vec2& c) {
  const Vec2 t = dam.b - dam.a, r = c - dam.a;
  return t.x() * r.y() - t.y() * r.x();
}

// Independent expectation for a dam spanning the whole basin: exactly the basin cells whose
// centre lies strictly on the seed's side of the dam line are wet.
void expect_one_side(const terrain::Dem& dem, const WaterGrid& w, const Segment& dam,
                     const Vec2& seed, std::size_t expected_count) {
  const double seed_side = side(dam, seed);
  std::size_t count = 0;
  for (int row = 0; row < dem.height(); ++row)
    for (int col = 0; col < dem.width(); ++col) {
      const Vec2 c = dem.geo.cell_centre_local(col, row);
      const bool expected = in_basin(c) && side(dam, c) * seed_side > 0.0;
      count += expected ? 1 : 0;
      EXPECT_EQ(w.depth[dem.index(col, row)] > 0.0, expected) << col << ", " << row;
    }
  EXPECT_EQ(count, expected_count);  // the predicate itself counts what the geometry says
  EXPECT_EQ(w.wet_cells(), expected_count);
}

TEST(LevelFill, FlatBasinFillsEveryBasinCellWithLevelMinusBed) {
  const terrain::Dem dem = basin();
  setup::FillReport r;
  const WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), std::nullopt, &r);
  EXPECT_EQ(w.width, 40);
  EXPECT_EQ(w.height, 30);
  ASSERT_TRUE(w.level.has_value());
  EXPECT_EQ(*w.level, 100.0);
  EXPECT_EQ(r.wet_cells, 600u);  // 30 x 20 basin cells
  EXPECT_DOUBLE_EQ(r.volume_m3, 600 * 10.0 * 100.0);
  EXPECT_DOUBLE_EQ(r.max_depth_m, 10.0);
  EXPECT_EQ(r.edge_cells, 0u);
  EXPECT_EQ(r.seed_col, 10);
  EXPECT_EQ(r.seed_row, 19);  // y = 105 -> (300 - 105) / 10 = 19.5
  EXPECT_EQ(r.seed_bed, 90.0);
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 40; ++col) {
      const double d = w.depth[dem.index(col, row)];
      EXPECT_EQ(d, in_basin(dem.geo.cell_centre_local(col, row)) ? 10.0 : 0.0) << col << ", " << row;
    }
}

TEST(LevelFill, SlopingValleyStaysUpstreamOfTheDam) {
  // Valley along x, bed rising upstream (towards x = 0) and towards both banks:
  // b = 100 + 0.05 (400 - x) + 0.1 |y - 150|. Dam across the valley at x = 300 (a cell edge),
  // bank to bank (y 0 .. 300). Level 112: the bed downstream of the dam (b >= 100) is lower
  // than upstream, so any leak would fill it.
  const auto bed = [](double x, double y) { return 100.0 + 0.05 * (400 - x) + 0.1 * std::abs(y - 150); };
  const terrain::Dem dem = terrain::Dem::from_function(40, 30, 10.0, bed);
  const Segment dam{Vec2(300, 0), Vec2(300, 300)};
  setup::FillReport r;
  const WaterGrid w = setup::fill_from_seed(dem, 112.0, Vec2(255, 155), dam, &r);
  std::size_t expected = 0;
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 40; ++col) {
      const Vec2 c = dem.geo.cell_centre_local(col, row);
      const bool wet = c.x() < 300 && bed(c.x(), c.y()) < 112.0;
      expected += wet ? 1 : 0;
      const double d = w.depth[dem.index(col, row)];
      if (wet) {
        EXPECT_NEAR(d, 112.0 - bed(c.x(), c.y()), 1e-12) << col << ", " << row;
      } else {
        EXPECT_EQ(d, 0.0) << col << ", " << row;
      }
    }
  // The sublevel set upstream: 0.05 (400 - x) + 0.1 |y - 150| < 12 with x < 300, a triangle
  // in x in (160, 300) of 98 cells: a real lake, and the downstream part (x > 300, bed
  // 100..105 on the thalweg) stays dry.
  EXPECT_GT(expected, 80u);
  EXPECT_EQ(r.wet_cells, expected);
  EXPECT_GT(r.dam_blocked_steps, 0u);
  EXPECT_NEAR(r.max_depth_m, 112.0 - bed(295, 155), 1e-12);  // deepest just upstream of the dam
  // Without the dam the same seed floods downstream as well.
  const WaterGrid open = setup::fill_from_seed(dem, 112.0, Vec2(255, 155), std::nullopt);
  EXPECT_GT(open.wet_cells(), expected + 50);
}

TEST(LevelFill, DamOnCellEdgeSplitsTheBasin) {
  const terrain::Dem dem = basin();
  const Segment dam{Vec2(200, 0), Vec2(200, 300)};  // between cols 19 and 20
  const WaterGrid left = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), dam);
  expect_one_side(dem, left, dam, Vec2(105, 105), 15 * 20);
  const WaterGrid right = setup::fill_from_seed(dem, 100.0, Vec2(305, 105), dam);
  expect_one_side(dem, right, dam, Vec2(305, 105), 15 * 20);
}

TEST(LevelFill, DamThroughCellCentresIsolatesThemAndDoesNotLeak) {
  const terrain::Dem dem = basin();
  // x = 205: through the centres of col 20. Every step into or along col 20 touches the dam.
  const Segment dam{Vec2(205, 0), Vec2(205, 300)};
  const WaterGrid left = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), dam);
  expect_one_side(dem, left, dam, Vec2(105, 105), 15 * 20);  // cols 5..19
  const WaterGrid right = setup::fill_from_seed(dem, 100.0, Vec2(305, 105), dam);
  expect_one_side(dem, right, dam, Vec2(305, 105), 14 * 20);  // cols 21..34
  // Horizontal dam along the centre row y = 155 (row 14), end to end.
  const Segment row_dam{Vec2(0, 155), Vec2(400, 155)};
  const WaterGrid south = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), row_dam);
  expect_one_side(dem, south, row_dam, Vec2(105, 105), 30 * 10);  // rows 15..24
}

TEST(LevelFill, DiagonalDamsDoNotLeak) {
  const terrain::Dem dem = basin();
  // 45 degrees through the cell centres (x - y = 100 holds at (105, 5), (115, 15), ...) and
  // through every cell corner on its way: the two cells that share a corner on the dam are
  // on opposite sides. From (100, 0) to (400, 300), across the whole basin.
  const Segment centres{Vec2(100, 0), Vec2(400, 300)};
  // Slope 2 through corners only (y = 2x - 300 at x = 10 i is a multiple of 10; at the centres
  // x = 10 i + 5 it is 10 (2 i) - 290, never a centre's 10 j + 5).
  const Segment corners{Vec2(150, 0), Vec2(300, 300)};
  // A shallow slope through neither (irrational-looking coordinates).
  const Segment shallow{Vec2(0, 71.3), Vec2(400, 231.7)};
  for (const Segment& dam : {centres, corners, shallow}) {
    for (const Vec2& seed : {Vec2(65, 235), Vec2(335, 65)}) {
      const WaterGrid w = setup::fill_from_seed(dem, 100.0, seed, dam);
      std::size_t expected = 0;
      for (int row = 0; row < 30; ++row)
        for (int col = 0; col < 40; ++col) {
          const Vec2 c = dem.geo.cell_centre_local(col, row);
          expected += (in_basin(c) && side(dam, c) * side(dam, seed) > 0.0) ? 1 : 0;
        }
      SCOPED_TRACE("dam (" + std::to_string(dam.a.x()) + ", " + std::to_string(dam.a.y()) +
                   ") seed " + std::to_string(seed.x()));
      EXPECT_GT(expected, 100u);
      EXPECT_LT(expected, 500u);  // a real split of the 600 cells
      expect_one_side(dem, w, dam, seed, expected);
    }
  }
}

TEST(LevelFill, WaterFlowsAroundTheEndOfAShortDam) {
  const terrain::Dem dem = basin();
  // Only from the south rim to the middle of the basin (y 0 .. 150): not a closure.
  const WaterGrid w =
      setup::fill_from_seed(dem, 100.0, Vec2(105, 105), Segment{Vec2(200, 0), Vec2(200, 150)});
  EXPECT_EQ(w.wet_cells(), 600u);
}

TEST(LevelFill, DiagonalRidgeOfDryCellsHolds) {
  // Inside the basin a one-cell-wide diagonal ridge at 130 m: cells with col - row == 10
  // (they touch only at corners). 8-connectivity would leak through every corner; the
  // 4-connected fill keeps the water on the seed's side.
  terrain::Dem dem = basin();
  std::size_t ridge = 0, seed_side = 0;
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 40; ++col) {
      const bool basin_cell = in_basin(dem.geo.cell_centre_local(col, row));
      if (!basin_cell) continue;
      if (col - row == 10) {
        dem.elevation[dem.index(col, row)] = 130.0;
        ++ridge;
      } else if (col - row < 10) {
        ++seed_side;
      }
    }
  ASSERT_GT(ridge, 10u);
  const WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(65, 65), std::nullopt);  // col 6, row 23
  EXPECT_EQ(w.wet_cells(), seed_side);
  for (int row = 0; row < 30; ++row)
    for (int col = 0; col < 40; ++col)
      if (col - row >= 10) {
        EXPECT_EQ(w.depth[dem.index(col, row)], 0.0) << col << ", " << row;
      }
}

TEST(LevelFill, StopsAtNodataAndNeverWetsIt) {
  terrain::Dem dem = basin();
  // A nodata column across the basin (col 20) with a low, meaningless elevation stored.
  for (int row = 0; row < 30; ++row) {
    dem.valid[dem.index(20, row)] = 0;
    dem.elevation[dem.index(20, row)] = -1000.0;
  }
  // And a nodata hole inside the left part.
  dem.valid[dem.index(10, 10)] = 0;
  const WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), std::nullopt);
  EXPECT_EQ(w.wet_cells(), 15u * 20u - 1u);
  EXPECT_EQ(w.depth[dem.index(10, 10)], 0.0);
  for (int row = 0; row < 30; ++row) {
    EXPECT_EQ(w.depth[dem.index(20, row)], 0.0);
    for (int col = 21; col < 40; ++col) EXPECT_EQ(w.depth[dem.index(col, row)], 0.0);
  }
}

TEST(LevelFill, ReportsWaterAtTheDemEdge) {
  const terrain::Dem dem = terrain::Dem::from_function(10, 8, 5.0, [](double, double) { return 0.0; });
  setup::FillReport r;
  const WaterGrid w = setup::fill_from_seed(dem, 1.5, Vec2(20, 20), std::nullopt, &r);
  EXPECT_EQ(r.wet_cells, 80u);
  EXPECT_EQ(r.edge_cells, 2u * 10u + 2u * 6u);
  EXPECT_DOUBLE_EQ(w.volume(), 80 * 25.0 * 1.5);
}

TEST(LevelFill, SeedOnTheFarBorderBelongsToTheLastCell) {
  const terrain::Dem dem = terrain::Dem::from_function(4, 3, 10.0, [](double, double) { return 0.0; });
  setup::FillReport r;
  setup::fill_from_seed(dem, 1.0, Vec2(40, 0), std::nullopt, &r);  // lower-right corner
  EXPECT_EQ(r.seed_col, 3);
  EXPECT_EQ(r.seed_row, 2);
}

TEST(LevelFill, LargeFillNeedsNoRecursion) {
  // 2000 x 2000 cells in one connected lake: a recursive fill would need a call depth of
  // ~4e6 frames; the explicit stack does it in one pass.
  const terrain::Dem dem =
      terrain::Dem::from_function(2000, 2000, 1.0, [](double x, double y) { return 0.001 * (x + y); });
  const auto t0 = std::chrono::steady_clock::now();
  const WaterGrid w = setup::fill_from_seed(dem, 10.0, Vec2(0.5, 0.5), std::nullopt);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(w.wet_cells(), 4000000u);  // max bed 0.001 * 3999 < 10
  RecordProperty("fill_seconds_4M_cells", std::to_string(seconds));
  std::printf("[ measure  ] level fill of 4e6 cells: %.3f s\n", seconds);
}

TEST(LevelFill, Errors) {
  terrain::Dem dem = basin();
  dem.source = "reservoir.tif";
  dem.valid[dem.index(10, 10)] = 0;
  // Seed outside: the message gives the seed and the extent in map coordinates.
  std::string m = input_error_of([&] { setup::fill_from_seed(dem, 100.0, Vec2(-10, 50), std::nullopt); });
  EXPECT_NE(m.find("outside"), std::string::npos) << m;
  EXPECT_NE(m.find("x = 499990"), std::string::npos) << m;
  EXPECT_NE(m.find("500400"), std::string::npos) << m;  // the extent
  EXPECT_NE(m.find("reservoir.tif"), std::string::npos) << m;
  // Seed on nodata (cell (10, 10): local centre (105, 195)).
  m = input_error_of([&] { setup::fill_from_seed(dem, 100.0, Vec2(102, 198), std::nullopt); });
  EXPECT_NE(m.find("nodata"), std::string::npos) << m;
  EXPECT_NE(m.find("col 10, row 10"), std::string::npos) << m;
  EXPECT_NE(m.find("x = 500102, y = 4400198"), std::string::npos) << m;
  // Seed bed above (and at) the level: the message gives the bed and the level.
  m = input_error_of([&] { setup::fill_from_seed(dem, 100.0, Vec2(15, 15), std::nullopt); });
  EXPECT_NE(m.find("120 m"), std::string::npos) << m;
  EXPECT_NE(m.find("level 100 m"), std::string::npos) << m;
  m = input_error_of([&] { setup::fill_from_seed(dem, 90.0, Vec2(105, 105), std::nullopt); });
  EXPECT_NE(m.find("at 90 m"), std::string::npos) << m;
  // Dam ends outside the extent (either end).
  m = input_error_of([&] {
    setup::fill_from_seed(dem, 100.0, Vec2(105, 105), Segment{Vec2(200, -5), Vec2(200, 300)});
  });
  EXPECT_NE(m.find("dam end at x = 500200, y = 4399995"), std::string::npos) << m;
  m = input_error_of([&] {
    setup::fill_from_seed(dem, 100.0, Vec2(105, 105), Segment{Vec2(200, 0), Vec2(401, 300)});
  });
  EXPECT_NE(m.find("dam end at x = 500401"), std::string::npos) << m;
  // Zero-length dam, seed cell on the dam, non-finite level.
  m = input_error_of([&] {
    setup::fill_from_seed(dem, 100.0, Vec2(105, 105), Segment{Vec2(200, 10), Vec2(200, 10)});
  });
  EXPECT_NE(m.find("zero length"), std::string::npos) << m;
  m = input_error_of([&] {
    setup::fill_from_seed(dem, 100.0, Vec2(107, 103), Segment{Vec2(105, 0), Vec2(105, 300)});
  });
  EXPECT_NE(m.find("too close to the dam"), std::string::npos) << m;
  // Seed just west of a dam at x = 104, but its cell's centre (105, 105) is east of it: the
  // fill would start on the side the user did not point at.
  m = input_error_of([&] {
    setup::fill_from_seed(dem, 100.0, Vec2(103, 105), Segment{Vec2(104, 0), Vec2(104, 300)});
  });
  EXPECT_NE(m.find("too close to the dam"), std::string::npos) << m;
  EXPECT_NE(m.find("x = 500103, y = 4400105"), std::string::npos) << m;
  m = input_error_of([&] {
    setup::fill_from_seed(dem, std::numeric_limits<double>::quiet_NaN(), Vec2(105, 105), std::nullopt);
  });
  EXPECT_NE(m.find("finite"), std::string::npos) << m;
  // A dam end exactly on the extent's border is accepted.
  EXPECT_NO_THROW(
      setup::fill_from_seed(dem, 100.0, Vec2(105, 105), Segment{Vec2(200, 0), Vec2(400, 300)}));
}

TEST(SegmentsTouch, ClosedTestWithEndsAndCollinearCases) {
  using setup::segments_touch;
  const Vec2 o(0, 0), e(10, 0);
  EXPECT_TRUE(segments_touch(o, e, Vec2(5, -1), Vec2(5, 1)));     // crossing
  EXPECT_TRUE(segments_touch(o, e, Vec2(5, 0), Vec2(5, 1)));      // T: end on the segment
  EXPECT_TRUE(segments_touch(o, e, Vec2(10, 0), Vec2(12, 3)));    // shared end
  EXPECT_TRUE(segments_touch(o, e, Vec2(8, 0), Vec2(20, 0)));     // collinear overlap
  EXPECT_TRUE(segments_touch(o, e, Vec2(-5, 0), Vec2(20, 0)));    // collinear, covering
  EXPECT_TRUE(segments_touch(Vec2(5, 0), Vec2(5, 0), o, e));      // a point on the segment
  EXPECT_FALSE(segments_touch(o, e, Vec2(11, 0), Vec2(20, 0)));   // collinear, apart
  EXPECT_FALSE(segments_touch(o, e, Vec2(0, 1), Vec2(10, 1)));    // parallel
  EXPECT_FALSE(segments_touch(o, e, Vec2(5, 0.5), Vec2(5, 1)));   // short of it
  EXPECT_FALSE(segments_touch(o, e, Vec2(11, -1), Vec2(11, 1)));  // beyond its end
  // Large local coordinates (a 100 km DEM): a step grazing the dam end still blocks.
  const Vec2 a(99995.0, 50000.0), b(99995.0, 50010.0);
  EXPECT_TRUE(segments_touch(Vec2(99990.0, 50010.0), Vec2(100000.0, 50010.0), a, b));
}

}  // namespace
