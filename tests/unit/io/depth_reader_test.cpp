// Initial-depth rasters: round trip on the DEM grid, nodata as dry, average resampling, every refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <functional>

#include "sphflood/core/error.hpp"
#include "sphflood/io/dem_reader.hpp"
#include "sphflood/io/depth_reader.hpp"
#include "sphflood/setup/seeding.hpp"
#include "support/input_errors.hpp"
#include "support/raster_files.hpp"
#include "support/temp_dirs.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::flat_test_dem;
using sphflood::testing::fresh_dir;
using sphflood::testing::input_error_of;
using sphflood::testing::RasterSpec;
using sphflood::testing::write_raster;

double depth_at(const setup::WaterGrid& w, int col, int row) { return w.depth[w.index(col, row)]; }

TEST(DepthReader, SameGridRoundTripWithNodataAsDry) {
  const auto dir = fresh_dir("depth_same");
  const terrain::Dem dem = flat_test_dem(dir);
  RasterSpec spec;
  spec.has_nodata = true;
  spec.nodata = -9999.0;
  // Depth 0.25 (col + 1) (row + 1) m, nodata on column 7 and NaN at (3, 4).
  write_raster(dir / "depth.tif", spec, [](int c, int r) {
    if (c == 7) return -9999.0;
    if (c == 3 && r == 4) return std::nan("");
    return 0.25 * (c + 1) * (r + 1);
  });
  const setup::WaterGrid w = io::read_initial_depth(dir / "depth.tif", dem.geo);
  ASSERT_EQ(w.width, 20);
  ASSERT_EQ(w.height, 10);
  ASSERT_EQ(w.depth.size(), 200u);
  EXPECT_DOUBLE_EQ(w.cell_area, 100.0);
  EXPECT_FALSE(w.level.has_value());
  EXPECT_NE(w.source.find("depth.tif"), std::string::npos);
  double volume = 0.0;
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 20; ++c) {
      const double expected = (c == 7 || (c == 3 && r == 4)) ? 0.0 : 0.25 * (c + 1) * (r + 1);
      EXPECT_FLOAT_EQ(depth_at(w, c, r), expected) << c << ", " << r;  // Float32 raster
      volume += expected * 100.0;
    }
  EXPECT_NEAR(w.volume(), volume, 1e-6 * volume);
  EXPECT_EQ(w.wet_cells(), 200u - 10u - 1u);
}

TEST(DepthReader, FinerRasterIsAveragedAndNodataCountsAsDry) {
  const auto dir = fresh_dir("depth_fine");
  const terrain::Dem dem = flat_test_dem(dir);
  RasterSpec spec;
  spec.width = 40;
  spec.height = 20;
  spec.gt = {500000.0, 5.0, 0.0, 4400000.0, 0.0, -5.0};
  spec.has_nodata = true;
  // 2 m everywhere except the north-west quarter-pixel of DEM cell (4, 2), which is nodata:
  // that DEM cell must average to 1.5 m (nodata dry), not 2 m (nodata skipped).
  write_raster(dir / "fine.tif", spec,
               [](int c, int r) { return (c == 8 && r == 4) ? -9999.0 : 2.0; });
  const setup::WaterGrid w = io::read_initial_depth(dir / "fine.tif", dem.geo);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 20; ++c)
      EXPECT_NEAR(depth_at(w, c, r), (c == 4 && r == 2) ? 1.5 : 2.0, 1e-12) << c << ", " << r;
  // Aligned averaging keeps the volume: 200 m^3 per DEM cell less one quarter-cell of 2 m.
  EXPECT_NEAR(w.volume(), 200 * 200.0 - 50.0, 1e-9);
}

TEST(DepthReader, PartialCoverLeavesTheRestDry) {
  const auto dir = fresh_dir("depth_partial");
  const terrain::Dem dem = flat_test_dem(dir);
  RasterSpec spec;
  spec.width = 5;
  spec.height = 4;
  spec.gt = {500050.0, 10.0, 0.0, 4399980.0, 0.0, -10.0};  // DEM cols 5..9, rows 2..5
  spec.epsg = 0;  // no CRS: taken as the DEM's
  write_raster(dir / "part.tif", spec, [](int, int) { return 3.0; });
  const setup::WaterGrid w = io::read_initial_depth(dir / "part.tif", dem.geo);
  EXPECT_EQ(w.wet_cells(), 20u);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 20; ++c) {
      const bool inside = c >= 5 && c <= 9 && r >= 2 && r <= 5;
      EXPECT_NEAR(depth_at(w, c, r), inside ? 3.0 : 0.0, 1e-12) << c << ", " << r;
    }
  // And it seeds: one particle per wet cell at the DEM spacing, the cell depth (no level).
  setup::SeedReport report;
  const auto f = setup::seed_particles(w, dem, 10.0, 1.2, 1e-3, setup::DepthSampling::kAuto, &report);
  EXPECT_EQ(f.size(), 20u);
  EXPECT_EQ(report.sampling, setup::DepthSampling::kCell);
  EXPECT_NEAR(report.lattice_volume_m3, 20 * 300.0, 1e-9);
}

TEST(DepthReader, NegativeDepthNamesTheCell) {
  const auto dir = fresh_dir("depth_negative");
  const terrain::Dem dem = flat_test_dem(dir);
  write_raster(dir / "neg.tif", RasterSpec{},
               [](int c, int r) { return (c == 6 && r == 3) ? -0.5 : 1.0; });
  const std::string m = input_error_of([&] { io::read_initial_depth(dir / "neg.tif", dem.geo); });
  EXPECT_NE(m.find("-0.5"), std::string::npos) << m;
  EXPECT_NE(m.find("col 6, row 3"), std::string::npos) << m;
  EXPECT_NE(m.find("x = 500065, y = 4399965"), std::string::npos) << m;
  EXPECT_NE(m.find("neg.tif"), std::string::npos) << m;
}

TEST(DepthReader, Refusals) {
  const auto dir = fresh_dir("depth_refusals");
  const terrain::Dem dem = flat_test_dem(dir);
  std::string m = input_error_of([&] { io::read_initial_depth(dir / "missing.tif", dem.geo); });
  EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
  m = input_error_of([&] { io::read_initial_depth(dir, dem.geo); });
  EXPECT_NE(m.find("directory"), std::string::npos) << m;
  { std::ofstream(dir / "empty.tif"); }
  m = input_error_of([&] { io::read_initial_depth(dir / "empty.tif", dem.geo); });
  EXPECT_NE(m.find("empty"), std::string::npos) << m;
  { std::ofstream(dir / "text.tif") << "not a raster\n"; }
  m = input_error_of([&] { io::read_initial_depth(dir / "text.tif", dem.geo); });
  EXPECT_NE(m.find("not a raster GDAL can read"), std::string::npos) << m;

  // No overlap: a raster 10 km east of the DEM.
  RasterSpec far;
  far.gt = {510000.0, 10.0, 0.0, 4400000.0, 0.0, -10.0};
  write_raster(dir / "far.tif", far, [](int, int) { return 1.0; });
  m = input_error_of([&] { io::read_initial_depth(dir / "far.tif", dem.geo); });
  EXPECT_NE(m.find("does not overlap"), std::string::npos) << m;
  EXPECT_NE(m.find("510000"), std::string::npos) << m;

  // CRS mismatch: UTM 14N against the DEM's UTM 13N; the fix names the DEM's EPSG code.
  RasterSpec other;
  other.epsg = 32614;
  write_raster(dir / "crs.tif", other, [](int, int) { return 1.0; });
  m = input_error_of([&] { io::read_initial_depth(dir / "crs.tif", dem.geo); });
  EXPECT_NE(m.find("zone 14N"), std::string::npos) << m;
  EXPECT_NE(m.find("gdalwarp -t_srs EPSG:32613"), std::string::npos) << m;

  // Rotated geotransform.
  RasterSpec rotated;
  rotated.gt = {500000.0, 10.0, 2.0, 4400000.0, 1.0, -10.0};
  write_raster(dir / "rot.tif", rotated, [](int, int) { return 1.0; });
  m = input_error_of([&] { io::read_initial_depth(dir / "rot.tif", dem.geo); });
  EXPECT_NE(m.find("rotated"), std::string::npos) << m;

  // Infinite depth is not nodata.
  write_raster(dir / "inf.tif", RasterSpec{},
               [](int c, int r) { return (c == 1 && r == 1) ? INFINITY : 1.0; });
  m = input_error_of([&] { io::read_initial_depth(dir / "inf.tif", dem.geo); });
  EXPECT_NE(m.find("col 1, row 1"), std::string::npos) << m;
}

}  // namespace
