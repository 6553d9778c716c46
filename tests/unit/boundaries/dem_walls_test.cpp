// DEM walls: traced polylines, orientation, holes, diagonal contacts, virtual particles on them.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "sphflood/boundaries/dem_walls.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/terrain/dem.hpp"

using sphflood::Vec2;
using sphflood::terrain::Dem;
using namespace sphflood::boundaries;

namespace {

Dem make_dem(int width, int height, double dx, const std::function<bool(int, int)>& valid) {
  Dem dem = Dem::from_function(width, height, dx, [](double, double) { return 0.0; });
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col) dem.valid[dem.index(col, row)] = valid(col, row) ? 1 : 0;
  return dem;
}

bool valid_at(const Dem& dem, const Vec2& local) {
  const Vec2 pix = dem.geo.pixel_of_local(local);
  const int col = static_cast<int>(std::floor(pix.x()));
  const int row = static_cast<int>(std::floor(pix.y()));
  return col >= 0 && row >= 0 && col < dem.width() && row < dem.height() &&
         dem.valid[dem.index(col, row)] != 0;
}

// The polygon's vertices starting at `first`, which must be one of them; empty if it is not.
std::vector<Vec2> rotated_to(const std::vector<Vec2>& pts, const Vec2& first) {
  for (std::size_t k = 0; k < pts.size(); ++k)
    if ((pts[k] - first).norm() < 1e-9) {
      std::vector<Vec2> out(pts.begin() + static_cast<long>(k), pts.end());
      out.insert(out.end(), pts.begin(), pts.begin() + static_cast<long>(k));
      return out;
    }
  return {};
}

void expect_vertices(const std::vector<Vec2>& pts, const std::vector<Vec2>& expected) {
  const auto got = rotated_to(pts, expected.front());
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k)
    EXPECT_NEAR((got[k] - expected[k]).norm(), 0.0, 1e-9) << "vertex " << k;
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// True when segments ab and cd cross transversally or overlap along a stretch; touching at a
// point (shared vertex, a vertex on the other segment) is allowed.
bool segments_cross(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  const double eps = 1e-9;
  if (((d1 > eps && d2 < -eps) || (d1 < -eps && d2 > eps)) &&
      ((d3 > eps && d4 < -eps) || (d3 < -eps && d4 > eps)))
    return true;
  if (std::abs(d1) < eps && std::abs(d2) < eps) {  // collinear: overlap of positive length?
    const Vec2 t = (b - a).normalized();
    const double s0 = 0.0, s1 = (b - a).norm();
    const double u0 = std::min((c - a).dot(t), (d - a).dot(t));
    const double u1 = std::max((c - a).dot(t), (d - a).dot(t));
    return std::min(s1, u1) - std::max(s0, u0) > eps;
  }
  return false;
}

void expect_no_crossings(const std::vector<WallPolyline>& lines) {
  struct Seg { Vec2 a, b; };
  std::vector<Seg> segs;
  for (const auto& l : lines)
    for (std::size_t k = 0; k < l.points.size(); ++k)
      segs.push_back({l.points[k], l.points[(k + 1) % l.points.size()]});
  for (std::size_t p = 0; p < segs.size(); ++p)
    for (std::size_t q = p + 1; q < segs.size(); ++q)
      EXPECT_FALSE(segments_cross(segs[p].a, segs[p].b, segs[q].a, segs[q].b))
          << segs[p].a.transpose() << " -> " << segs[p].b.transpose() << " and "
          << segs[q].a.transpose() << " -> " << segs[q].b.transpose();
}

// Virtual particles on the DEM walls: every wall particle's normal points into a valid cell;
// corner extensions, which lie beyond a convex corner, point into nodata or off the raster.
void expect_normals_into_valid_cells(const Dem& dem, double dx_v) {
  const VirtualWalls walls(dem_wall_polylines(dem), dx_v);
  ASSERT_GT(walls.size(), 0u);
  const double eps = 0.05 * dem.geo.pixel_width();
  for (const auto& p : walls.particles()) {
    EXPECT_NEAR(p.n.norm(), 1.0, 1e-12);
    const bool into_valid = valid_at(dem, p.x + eps * p.n);
    if (p.corner_extension)
      EXPECT_FALSE(into_valid) << p.x.transpose();
    else
      EXPECT_TRUE(into_valid) << p.x.transpose() << " n " << p.n.transpose();
  }
}

}  // namespace

TEST(DemWalls, FullRectangleIsTheRasterExtent) {
  const Dem dem = make_dem(6, 4, 2.0, [](int, int) { return true; });
  const auto lines = dem_wall_polylines(dem);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_TRUE(lines[0].closed);
  EXPECT_EQ(lines[0].side, FluidSide::kLeft);
  EXPECT_DOUBLE_EQ(signed_area(lines[0].points), 96.0);  // counter-clockwise
  expect_vertices(lines[0].points, {{0, 0}, {12, 0}, {12, 8}, {0, 8}});
  expect_normals_into_valid_cells(dem, 1.0);
}

TEST(DemWalls, LocalCoordinatesForMapAndSouthUpRasters) {
  Dem dem = make_dem(5, 3, 10.0, [](int, int) { return true; });
  dem.geo.geotransform = {500000.0, 10.0, 0.0, 4200030.0, 0.0, -10.0};  // UTM-like, north up
  dem.geo.set_origin_lower_left();
  auto lines = dem_wall_polylines(dem);
  ASSERT_EQ(lines.size(), 1u);
  expect_vertices(lines[0].points, {{0, 0}, {50, 0}, {50, 30}, {0, 30}});

  dem.geo.geotransform = {500000.0, 10.0, 0.0, 4200000.0, 0.0, 10.0};  // rows run north
  dem.geo.set_origin_lower_left();
  dem.valid[dem.index(4, 0)] = 0;  // row 0 is now the south row: lower-right cell missing
  lines = dem_wall_polylines(dem);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_DOUBLE_EQ(signed_area(lines[0].points), 1400.0);
  expect_vertices(lines[0].points, {{0, 0}, {40, 0}, {40, 10}, {50, 10}, {50, 30}, {0, 30}});
  expect_normals_into_valid_cells(dem, 5.0);
}

TEST(DemWalls, RotatedRasterFollowsItsAxes) {
  Dem dem = make_dem(4, 3, 1.0, [](int, int) { return true; });
  dem.geo.geotransform = {10.0, 2.0, 0.5, 20.0, 0.4, -1.5};  // sheared and rotated, north up
  dem.geo.origin = Vec2(10.0, 20.0);
  const auto lines = dem_wall_polylines(dem);
  ASSERT_EQ(lines.size(), 1u);
  // Corners of the raster in local coordinates, counter-clockwise; area 12 |det| = 12 * 3.2.
  EXPECT_NEAR(signed_area(lines[0].points), 12.0 * 3.2, 1e-9);
  expect_vertices(lines[0].points, {{1.5, -4.5}, {9.5, -2.9}, {8.0, 1.6}, {0, 0}});
}

TEST(DemWalls, HoleGivesAClockwiseInnerPolyline) {
  // 10 x 8 cells of 1 m with a 3 x 2 nodata hole at columns 3-5, rows 2-3 (y from 4 to 6 m).
  const Dem dem =
      make_dem(10, 8, 1.0, [](int c, int r) { return !(c >= 3 && c <= 5 && r >= 2 && r <= 3); });
  const auto lines = dem_wall_polylines(dem);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_DOUBLE_EQ(signed_area(lines[0].points), 80.0);
  expect_vertices(lines[0].points, {{0, 0}, {10, 0}, {10, 8}, {0, 8}});
  EXPECT_DOUBLE_EQ(signed_area(lines[1].points), -6.0);
  expect_vertices(lines[1].points, {{3, 4}, {3, 6}, {6, 6}, {6, 4}});  // clockwise
  expect_no_crossings(lines);
  expect_normals_into_valid_cells(dem, 0.5);
  // Hole walls face outwards from the hole.
  const VirtualWalls walls(lines, 0.5);
  const int at = [&] {
    for (std::size_t v = 0; v < walls.size(); ++v)
      if ((walls[v].x - Vec2(4.5, 6.0)).norm() < 1e-9) return static_cast<int>(v);
    return -1;
  }();
  ASSERT_GE(at, 0);
  EXPECT_NEAR((walls[at].n - Vec2(0, 1)).norm(), 0.0, 1e-12);
}

TEST(DemWalls, LShapedRegion) {
  // Valid: the three left columns and the three bottom rows (rows 3-5) of a 6 x 6 raster.
  const Dem dem = make_dem(6, 6, 1.0, [](int c, int r) { return c < 3 || r >= 3; });
  const auto lines = dem_wall_polylines(dem);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_DOUBLE_EQ(signed_area(lines[0].points), 27.0);
  expect_vertices(lines[0].points, {{0, 0}, {6, 0}, {6, 3}, {3, 3}, {3, 6}, {0, 6}});
  expect_normals_into_valid_cells(dem, 0.5);
  // The reflex corner (3, 3) has no extension particles, the convex ones two each.
  const VirtualWalls walls(lines, 0.5);
  int extensions = 0;
  for (const auto& p : walls.particles()) extensions += p.corner_extension ? 1 : 0;
  EXPECT_EQ(extensions, 10);
}

TEST(DemWalls, DiagonalValidCellsAreSeparateRegions) {
  // Checkerboard 2 x 2: valid cells meet only at the centre node (1, 1). 4-connectivity: two
  // unit squares touching at that node, no crossing, no opening between them.
  const Dem dem = make_dem(2, 2, 1.0, [](int c, int r) { return c == r; });
  const auto lines = dem_wall_polylines(dem);
  ASSERT_EQ(lines.size(), 2u);
  for (const auto& l : lines) {
    EXPECT_DOUBLE_EQ(signed_area(l.points), 1.0);
    EXPECT_EQ(l.points.size(), 4u);
    EXPECT_FALSE(rotated_to(l.points, Vec2(1, 1)).empty());
  }
  expect_no_crossings(lines);
  expect_normals_into_valid_cells(dem, 0.5);
  // At the contact node the two regions keep one particle each, with opposite normals.
  const VirtualWalls walls(lines, 0.5);
  std::vector<Vec2> normals;
  for (const auto& p : walls.particles())
    if ((p.x - Vec2(1, 1)).norm() < 1e-9) normals.push_back(p.n);
  ASSERT_EQ(normals.size(), 2u);
  EXPECT_NEAR((normals[0] + normals[1]).norm(), 0.0, 1e-12);
}

TEST(DemWalls, DiagonalNodataCellsFormOneHole) {
  // Nodata at (1, 1) and (2, 2) of a 4 x 4 raster touch at a corner: one hole (8-connected
  // nodata) whose polyline passes the contact node twice without crossing itself.
  const Dem dem = make_dem(
      4, 4, 1.0, [](int c, int r) { return !((c == 1 && r == 1) || (c == 2 && r == 2)); });
  const auto lines = dem_wall_polylines(dem);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_DOUBLE_EQ(signed_area(lines[0].points), 16.0);
  EXPECT_DOUBLE_EQ(signed_area(lines[1].points), -2.0);
  ASSERT_EQ(lines[1].points.size(), 8u);
  const Vec2 node(2, 2);  // between rows 1 and 2 (y = 2) and columns 1 and 2 (x = 2)
  EXPECT_EQ(std::count_if(lines[1].points.begin(), lines[1].points.end(),
                          [&](const Vec2& p) { return (p - node).norm() < 1e-9; }),
            2);
  expect_no_crossings(lines);
  expect_normals_into_valid_cells(dem, 0.5);
}

TEST(DemWalls, RandomMasksGiveNonCrossingWallsAroundTheValidArea) {
  std::mt19937 rng(11);
  std::bernoulli_distribution nodata(0.3);
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<char> mask(12 * 10);
    for (auto& m : mask) m = nodata(rng) ? 0 : 1;
    const Dem dem = make_dem(12, 10, 0.5, [&](int c, int r) { return mask[r * 12 + c] != 0; });
    const auto lines = dem_wall_polylines(dem);
    // Green's theorem: the signed areas of all boundaries add up to the valid area.
    double area = 0.0;
    for (const auto& l : lines) {
      area += signed_area(l.points);
      for (std::size_t k = 0; k < l.points.size(); ++k) {
        const Vec2 a = l.points[k], b = l.points[(k + 1) % l.points.size()];
        const Vec2 c = l.points[(k + 2) % l.points.size()];
        EXPECT_TRUE(std::abs(a.x() - b.x()) < 1e-12 || std::abs(a.y() - b.y()) < 1e-12);
        EXPECT_GT(std::abs(cross(b - a, c - b)), 1e-12);  // collinear faces were joined
      }
    }
    EXPECT_NEAR(area, dem.valid_area(), 1e-9);
    expect_no_crossings(lines);
    expect_normals_into_valid_cells(dem, 0.25);
  }
}

TEST(DemWalls, EmptyAndMismatchedMasks) {
  const Dem none = make_dem(3, 3, 1.0, [](int, int) { return false; });
  EXPECT_TRUE(dem_wall_polylines(none).empty());
  Dem bad = make_dem(3, 3, 1.0, [](int, int) { return true; });
  bad.valid.pop_back();
  EXPECT_THROW(dem_wall_polylines(bad), sphflood::InputError);
}

// An inflow gate on the west side of a closed 100 m square: the wall there opens between the
// gate's ends, the rest stays, as one open polyline with the same fluid side.
TEST(OpenGates, CutsTheWallInTheGateOnly) {
  using sphflood::Vec2;
  sphflood::boundaries::WallPolyline square{{Vec2(0, 0), Vec2(100, 0), Vec2(100, 100), Vec2(0, 100)}, true};
  sphflood::boundaries::WallPolyline island{{Vec2(40, 40), Vec2(40, 60), Vec2(60, 60), Vec2(60, 40)}, true};
  sphflood::boundaries::OpenBoundary gate;
  gate.start = Vec2(0, 80);  // domain on the left of start -> end: x > 0
  gate.end = Vec2(0, 20);
  const auto walls = sphflood::boundaries::open_gates({square, island}, {gate}, 1.0, 10.0);
  ASSERT_EQ(walls.size(), 2u);
  const auto& cut = walls[0];
  EXPECT_FALSE(cut.closed);
  const std::vector<Vec2> expected{Vec2(0, 20), Vec2(0, 0), Vec2(100, 0), Vec2(100, 100), Vec2(0, 100), Vec2(0, 80)};
  ASSERT_EQ(cut.points.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_NEAR(cut.points[k].x(), expected[k].x(), 1e-12) << k;
    EXPECT_NEAR(cut.points[k].y(), expected[k].y(), 1e-12) << k;
  }
  EXPECT_TRUE(walls[1].closed);  // away from the gate: unchanged
  EXPECT_EQ(walls[1].points, island.points);
  // No gates: the walls come back as they were.
  EXPECT_EQ(sphflood::boundaries::open_gates({square}, {}, 1.0, 10.0)[0].points, square.points);
}
