// Source masks: same grid, nearest resampling, reprojection, nodata, and every refusal.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "sphflood/core/error.hpp"
#include "sphflood/io/dem_reader.hpp"
#include "sphflood/io/source_mask.hpp"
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

bool flagged(const transport::MaskGrid& m, int col, int row) {  // DEM (col, row), row 0 north
  return m.inside[static_cast<std::size_t>(m.ny - 1 - row) * m.nx + col] != 0;
}

TEST(SourceMask, SameGridKeepsCellsAndNodataIsOutside) {
  const auto dir = fresh_dir("mask_same");
  const terrain::Dem dem = flat_test_dem(dir);
  RasterSpec spec;
  spec.type = GDT_Byte;
  spec.has_nodata = true;
  spec.nodata = 255;
  // Inside: cols 2..4, rows 1..3, except (3, 2) which holds the nodata value 255 (> 0 but no data).
  write_raster(dir / "mask.tif", spec, [](int c, int r) {
    if (c == 3 && r == 2) return 255.0;
    return (c >= 2 && c <= 4 && r >= 1 && r <= 3) ? 1.0 : 0.0;
  });
  const transport::MaskGrid m = io::read_source_mask(dir / "mask.tif", dem.geo);
  EXPECT_EQ(m.nx, 20);
  EXPECT_EQ(m.ny, 10);
  EXPECT_DOUBLE_EQ(m.dx, 10.0);
  EXPECT_DOUBLE_EQ(m.dy, 10.0);
  EXPECT_DOUBLE_EQ(m.origin.x(), 0.0);
  EXPECT_DOUBLE_EQ(m.origin.y(), 0.0);
  EXPECT_EQ(m.inside_count(), 8u);
  for (int row = 0; row < 10; ++row)
    for (int col = 0; col < 20; ++col) {
      const bool expected = col >= 2 && col <= 4 && row >= 1 && row <= 3 && !(col == 3 && row == 2);
      EXPECT_EQ(flagged(m, col, row), expected) << col << ", " << row;
      // The flag and the containment test agree at the DEM cell centres (local frame).
      EXPECT_EQ(m.contains(dem.geo.cell_centre_local(col, row)), expected) << col << ", " << row;
    }
}

TEST(SourceMask, CoarserOffsetGridIsResampledByNearest) {
  const auto dir = fresh_dir("mask_coarse");
  const terrain::Dem dem = flat_test_dem(dir);
  RasterSpec spec;
  spec.width = 6;
  spec.height = 4;
  spec.gt = {499992.0, 25.0, 0.0, 4400012.0, 0.0, -25.0};  // 25 m pixels, shifted by 2 m
  // Only mask pixel (2, 1) = x [500042, 500067), y [4399962, 4399987) is inside (negative values
  // are outside too); no DEM cell centre lies on a pixel edge.
  write_raster(dir / "coarse.tif", spec,
               [](int c, int r) { return c == 2 && r == 1 ? 3.0 : -1.0; });
  const transport::MaskGrid m = io::read_source_mask(dir / "coarse.tif", dem.geo);
  ASSERT_EQ(m.nx, 20);
  ASSERT_EQ(m.ny, 10);
  for (int row = 0; row < 10; ++row)
    for (int col = 0; col < 20; ++col) {
      const Vec2 c = dem.geo.cell_centre_map(col, row);
      const bool expected =
          c.x() > 500042.0 && c.x() < 500067.0 && c.y() > 4399962.0 && c.y() < 4399987.0;
      EXPECT_EQ(flagged(m, col, row), expected) << col << ", " << row;
    }
  EXPECT_EQ(m.inside_count(), 9u);  // DEM cols 4..6 x rows 1..3
}

TEST(SourceMask, GeographicMaskIsReprojectedOntoTheDem) {
  const auto dir = fresh_dir("mask_geographic");
  const terrain::Dem dem = flat_test_dem(dir);
  RasterSpec spec;
  spec.epsg = 4326;
  spec.width = 40;
  spec.height = 100;
  spec.gt = {-105.001, 0.0001, 0.0, 39.80, 0.0, -0.001};
  // Inside west of lon -104.9995, which in UTM 13N at the DEM's latitude is x = 500042.83 m
  // (gdaltransform): DEM columns 0..3 (centres up to 500035) inside, column 4 (500045) outside.
  write_raster(dir / "geo_mask.tif", spec, [](int c, int) { return c < 15 ? 1.0 : 0.0; });
  const transport::MaskGrid m = io::read_source_mask(dir / "geo_mask.tif", dem.geo);
  for (int row = 0; row < 10; ++row)
    for (int col = 0; col < 20; ++col)
      EXPECT_EQ(flagged(m, col, row), col <= 3) << col << ", " << row;
}

TEST(SourceMask, RefusalsNameTheFileAndTheProblem) {
  const auto dir = fresh_dir("mask_refusals");
  const terrain::Dem dem = flat_test_dem(dir);
  std::string message = input_error_of([&] { io::read_source_mask(dir / "missing.tif", dem.geo); });
  EXPECT_NE(message.find("missing.tif"), std::string::npos) << message;
  EXPECT_NE(message.find("does not exist"), std::string::npos) << message;

  RasterSpec far;
  far.gt = {600000.0, 10.0, 0.0, 4400000.0, 0.0, -10.0};
  write_raster(dir / "far.tif", far, [](int, int) { return 1.0; });
  message = input_error_of([&] { io::read_source_mask(dir / "far.tif", dem.geo); });
  EXPECT_NE(message.find("far.tif"), std::string::npos) << message;
  EXPECT_NE(message.find("does not overlap the DEM"), std::string::npos) << message;

  write_raster(dir / "zeros.tif", RasterSpec{}, [](int, int) { return 0.0; });
  message = input_error_of([&] { io::read_source_mask(dir / "zeros.tif", dem.geo); });
  EXPECT_NE(message.find("no cell > 0"), std::string::npos) << message;

  // An engineering (local) CRS has no transformation to UTM.
  RasterSpec local;
  local.epsg = 0;
  write_raster(dir / "local_crs.tif", local, [](int, int) { return 1.0; });
  {
    GDALDataset* ds =
        GDALDataset::Open((dir / "local_crs.tif").c_str(), GDAL_OF_RASTER | GDAL_OF_UPDATE);
    ASSERT_NE(ds, nullptr);
    ds->SetProjection(
        R"(LOCAL_CS["site grid",UNIT["metre",1],AXIS["Easting",EAST],AXIS["Northing",NORTH]])");
    GDALClose(ds);
  }
  message = input_error_of([&] { io::read_source_mask(dir / "local_crs.tif", dem.geo); });
  EXPECT_NE(message.find("local_crs.tif"), std::string::npos) << message;
  EXPECT_NE(message.find("cannot be transformed"), std::string::npos) << message;
  EXPECT_NE(message.find("gdalwarp"), std::string::npos) << message;

  // Two bands.
  {
    GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GTiff");
    GDALDataset* ds = driver->Create((dir / "two.tif").c_str(), 4, 4, 2, GDT_Byte, nullptr);
    double gt[6] = {500000.0, 10.0, 0.0, 4400000.0, 0.0, -10.0};
    ds->SetGeoTransform(gt);
    GDALClose(ds);
  }
  message = input_error_of([&] { io::read_source_mask(dir / "two.tif", dem.geo); });
  EXPECT_NE(message.find("2 bands"), std::string::npos) << message;
}

TEST(SourceMask, MaskWithoutCrsIsTakenInTheDemsAndResolvesToASource) {
  const auto dir = fresh_dir("mask_resolve");
  const terrain::Dem dem = flat_test_dem(dir);
  RasterSpec spec;
  spec.epsg = 0;
  write_raster(dir / "plain.tif", spec, [](int c, int r) { return c == 7 && r == 8 ? 1.0 : 0.0; });
  scene::SourceSpec s;
  s.name = "spill";
  s.origin = "test";
  s.shape = scene::SourceShape::kMask;
  s.mask = dir / "plain.tif";
  s.c0 = 2.0;
  const auto sources = io::resolve_sources({s}, dem.geo);
  ASSERT_EQ(sources.size(), 1u);
  EXPECT_EQ(sources[0].name, "spill");
  EXPECT_EQ(sources[0].c0, 2.0);
  // Cell (7, 8) centre in local coordinates: (75, 15).
  EXPECT_TRUE(sources[0].region.contains(Vec2(75.0, 15.0)));
  EXPECT_FALSE(sources[0].region.contains(Vec2(75.0, 25.0)));
  EXPECT_FALSE(sources[0].region.contains(Vec2(65.0, 15.0)));
}

}  // namespace
