// DEM and roughness ingestion: georeferencing, masks, registration, reprojection, refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/io/dem_reader.hpp"
#include "support/raster_files.hpp"
#include "support/temp_dirs.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::fresh_dir;
using sphflood::testing::RasterSpec;
using sphflood::testing::write_raster;

TEST(DemReader, ReadsGeoreferencingValuesAndNodataMask) {
  const auto dir = fresh_dir("read_basic");
  RasterSpec spec;
  spec.has_nodata = true;
  write_raster(dir / "dem.tif", spec, [](int c, int r) { return c == 3 && r == 2 ? -9999.0 : 100.0 + c + 0.5 * r; });
  const terrain::Dem dem = io::read_dem(dir / "dem.tif");
  EXPECT_EQ(dem.width(), 20);
  EXPECT_EQ(dem.height(), 10);
  ASSERT_TRUE(dem.geo.epsg.has_value());
  EXPECT_EQ(*dem.geo.epsg, 32613);
  EXPECT_NE(dem.geo.crs_name.find("UTM zone 13N"), std::string::npos);
  EXPECT_FALSE(dem.geo.geographic);
  EXPECT_EQ(dem.valid_count(), 199u);
  EXPECT_EQ(dem.valid[dem.index(3, 2)], 0);
  EXPECT_DOUBLE_EQ(dem.elevation[dem.index(5, 4)], 107.0);
  // Local origin is the lower-left corner; the centre of cell (0, 0) is half a cell in.
  EXPECT_DOUBLE_EQ(dem.geo.origin.x(), 500000.0);
  EXPECT_DOUBLE_EQ(dem.geo.origin.y(), 4400000.0 - 100.0);
  const Vec2 c = dem.geo.cell_centre_local(0, 0);
  EXPECT_DOUBLE_EQ(c.x(), 5.0);
  EXPECT_DOUBLE_EQ(c.y(), 95.0);
}

TEST(DemReader, NanAndInfinityAreNodata) {
  const auto dir = fresh_dir("read_nan");
  RasterSpec spec;
  write_raster(dir / "dem.tif", spec, [](int c, int) {
    if (c == 0) return std::numeric_limits<double>::quiet_NaN();
    if (c == 1) return std::numeric_limits<double>::infinity();
    if (c == 2) return -std::numeric_limits<double>::infinity();
    return 10.0;
  });
  const terrain::Dem dem = io::read_dem(dir / "dem.tif");
  EXPECT_EQ(dem.valid_count(), 17u * 10u);
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(dem.valid[dem.index(c, r)], 0);
}

TEST(DemReader, AnyNumericDataType) {
  const auto dir = fresh_dir("read_types");
  for (GDALDataType type : {GDT_Byte, GDT_Int16, GDT_UInt16, GDT_Int32, GDT_Float64}) {
    RasterSpec spec;
    spec.type = type;
    spec.has_nodata = true;
    spec.nodata = 0;
    const auto path = dir / (std::string(GDALGetDataTypeName(type)) + ".tif");
    write_raster(path, spec, [](int c, int r) { return c == 0 ? 0.0 : double(c + r); });
    const terrain::Dem dem = io::read_dem(path);
    EXPECT_EQ(dem.valid_count(), 190u) << GDALGetDataTypeName(type);
    EXPECT_DOUBLE_EQ(dem.elevation[dem.index(7, 3)], 10.0) << GDALGetDataTypeName(type);
  }
}

TEST(DemReader, AreaAndPointRegistrationPlaceCentresCorrectly) {
  // ESRI ASCII grids state either the lower-left corner or the lower-left cell centre.
  const auto dir = fresh_dir("registration");
  {
    std::ofstream out(dir / "corner.asc");
    out << "ncols 4\nnrows 3\nxllcorner 1000\nyllcorner 2000\ncellsize 10\n"
           "NODATA_value -9999\n1 2 3 4\n5 6 7 8\n9 10 11 12\n";
  }
  {
    std::ofstream out(dir / "centre.asc");
    out << "ncols 4\nnrows 3\nxllcenter 1000\nyllcenter 2000\ncellsize 10\n"
           "NODATA_value -9999\n1 2 3 4\n5 6 7 8\n9 10 11 12\n";
  }
  const terrain::Dem corner = io::read_dem(dir / "corner.asc");
  const terrain::Dem centre = io::read_dem(dir / "centre.asc");
  // Lower-left cell is (col 0, row 2). Corner-registered: its centre is at (1005, 2005).
  const Vec2 a = corner.geo.cell_centre_map(0, 2);
  EXPECT_DOUBLE_EQ(a.x(), 1005.0);
  EXPECT_DOUBLE_EQ(a.y(), 2005.0);
  // Centre-registered: the stated point is the centre itself.
  const Vec2 b = centre.geo.cell_centre_map(0, 2);
  EXPECT_DOUBLE_EQ(b.x(), 1000.0);
  EXPECT_DOUBLE_EQ(b.y(), 2000.0);

  // A GeoTIFF flagged PixelIsPoint: GDAL reports a corner-based geotransform, so the centre of
  // cell (0, 0) is where the writer put it, and the flag is recorded.
  RasterSpec spec;
  spec.area_or_point = "Point";
  write_raster(dir / "point.tif", spec, [](int, int) { return 1.0; });
  const terrain::Dem point = io::read_dem(dir / "point.tif");
  EXPECT_TRUE(point.geo.point_registered);
  EXPECT_DOUBLE_EQ(point.geo.cell_centre_map(0, 0).x(), 500005.0);
  EXPECT_DOUBLE_EQ(point.geo.cell_centre_map(0, 0).y(), 4399995.0);
}

TEST(DemReader, GeographicDemIsReprojectedToUtmOrRefused) {
  const auto dir = fresh_dir("geographic");
  RasterSpec spec;
  spec.epsg = 4326;
  spec.width = 60;
  spec.height = 40;
  spec.gt = {-105.55, 0.000833333333, 0.0, 40.21, 0.0, -0.000833333333};
  write_raster(dir / "geo.tif", spec, [](int c, int r) { return 2000.0 + c - r; });
  const terrain::Dem dem = io::read_dem(dir / "geo.tif");
  ASSERT_TRUE(dem.geo.epsg.has_value());
  EXPECT_EQ(*dem.geo.epsg, 32613);  // -105.5 deg lies in UTM zone 13 north
  EXPECT_FALSE(dem.geo.geographic);
  EXPECT_NE(dem.reprojection_note.find("EPSG:32613"), std::string::npos);
  // Ground resolution: sqrt(71 m * 92 m) ~ 81 m.
  EXPECT_NEAR(dem.geo.pixel_width(), 81.0, 2.0);
  const auto [lo, hi] = dem.elevation_range();
  EXPECT_GE(lo, 2000.0 - 40.0);
  EXPECT_LE(hi, 2000.0 + 60.0);

  io::DemReadOptions refuse;
  refuse.geographic = io::GeographicPolicy::kRefuse;
  try {
    io::read_dem(dir / "geo.tif", refuse);
    FAIL() << "a geographic DEM must be refused";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gdalwarp -t_srs EPSG:32613"), std::string::npos) << e.what();
  }
}

TEST(DemReader, RotatedGeotransformIsRefused) {
  const auto dir = fresh_dir("rotated");
  RasterSpec spec;
  spec.gt = {500000.0, 10.0, 2.0, 4400000.0, 1.0, -10.0};
  write_raster(dir / "rot.tif", spec, [](int, int) { return 1.0; });
  try {
    io::read_dem(dir / "rot.tif");
    FAIL() << "rotated raster accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rotated"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("rot.tif"), std::string::npos);
  }
}

TEST(DemReader, BadFilesGiveMessagesNamingThem) {
  const auto dir = fresh_dir("bad_files");
  const auto expect_error = [](const std::filesystem::path& p, const std::string& fragment) {
    try {
      io::read_dem(p);
      FAIL() << p << " accepted";
    } catch (const InputError& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(p.filename().string()), std::string::npos) << m;
      EXPECT_NE(m.find(fragment), std::string::npos) << m;
      EXPECT_EQ(e.code(), ExitCode::kBadInput);
    }
  };
  expect_error(dir / "missing.tif", "does not exist");
  { std::ofstream(dir / "text.tif") << "this is not a GeoTIFF\n"; }
  expect_error(dir / "text.tif", "not a raster");
  { std::ofstream(dir / "empty.tif"); }
  expect_error(dir / "empty.tif", "empty");
  RasterSpec spec;
  spec.has_nodata = true;
  write_raster(dir / "allnodata.tif", spec, [](int, int) { return -9999.0; });
  expect_error(dir / "allnodata.tif", "no valid cells");
}

TEST(DemReader, BedSpacingAveragesOntoAlignedCoarserGrid) {
  const auto dir = fresh_dir("bed_spacing");
  RasterSpec spec;  // 20 x 10 cells of 10 m
  write_raster(dir / "dem.tif", spec, [](int c, int r) { return double(c % 2 + 10 * (r % 2)); });
  io::DemReadOptions options;
  options.bed_spacing_m = 20.0;
  const terrain::Dem dem = io::read_dem(dir / "dem.tif", options);
  EXPECT_EQ(dem.width(), 10);
  EXPECT_EQ(dem.height(), 5);
  EXPECT_DOUBLE_EQ(dem.geo.geotransform[0], 500000.0);
  EXPECT_DOUBLE_EQ(dem.geo.geotransform[3], 4400000.0);
  // Each 2 x 2 block holds 0, 1, 10, 11: its average is 5.5.
  for (double z : dem.elevation) EXPECT_NEAR(z, 5.5, 1e-12);
  options.bed_spacing_m = 5.0;
  EXPECT_THROW(io::read_dem(dir / "dem.tif", options), InputError);
}

TEST(Roughness, ConstantMustBePositiveAndAtMostOne) {
  EXPECT_DOUBLE_EQ(io::constant_roughness(0.035).constant, 0.035);
  EXPECT_THROW(io::constant_roughness(0.0), InputError);
  EXPECT_THROW(io::constant_roughness(-0.01), InputError);
  EXPECT_THROW(io::constant_roughness(1.5), InputError);
}

TEST(Roughness, RasterOnAnotherGridIsResampledOntoTheDem) {
  const auto dir = fresh_dir("roughness_resample");
  RasterSpec dem_spec;  // 20 x 10 cells of 10 m
  write_raster(dir / "dem.tif", dem_spec, [](int, int) { return 5.0; });
  RasterSpec n_spec;    // 10 x 5 cells of 20 m over the same extent: left half 0.02, right 0.06
  n_spec.width = 10;
  n_spec.height = 5;
  n_spec.gt = {500000.0, 20.0, 0.0, 4400000.0, 0.0, -20.0};
  write_raster(dir / "n.tif", n_spec, [](int c, int) { return c < 5 ? 0.02 : 0.06; });
  const terrain::Dem dem = io::read_dem(dir / "dem.tif");
  const terrain::Roughness r = io::roughness_from_spec((dir / "n.tif").string(), dem);
  ASSERT_EQ(r.per_cell.size(), dem.cell_count());
  EXPECT_NEAR(r.per_cell[dem.index(3, 4)], 0.02, 1e-7);
  EXPECT_NEAR(r.per_cell[dem.index(15, 4)], 0.06, 1e-7);
  EXPECT_DOUBLE_EQ(io::roughness_from_spec("0.04", dem).constant, 0.04);
}

TEST(Roughness, BadCellIsNamedWithFileAndCell) {
  const auto dir = fresh_dir("roughness_bad");
  RasterSpec spec;
  write_raster(dir / "dem.tif", spec, [](int, int) { return 5.0; });
  write_raster(dir / "n.tif", spec, [](int c, int r) { return c == 7 && r == 3 ? -0.01 : 0.03; });
  const terrain::Dem dem = io::read_dem(dir / "dem.tif");
  try {
    io::read_roughness(dir / "n.tif", dem);
    FAIL() << "negative Manning n accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("n.tif"), std::string::npos) << m;
    EXPECT_NE(m.find("col 7, row 3"), std::string::npos) << m;
  }
}

TEST(DemReader, RealDemsReportTheirCrsAndExtent) {
  // The three real DEMs of tests/data/real (copied from the project's shared data set).
  const std::filesystem::path real = std::filesystem::path(SPHFLOOD_TEST_DATA) / "real";
  const terrain::Dem lh = io::read_dem(real / "lefthand_creek_co_srtmgl3_utm13n_90m.tif");
  EXPECT_EQ(lh.geo.epsg.value_or(0), 32613);
  EXPECT_EQ(lh.width(), 190);
  EXPECT_EQ(lh.height(), 150);
  const auto e = lh.geo.extent();
  EXPECT_DOUBLE_EQ(e[0], 453060.0);
  EXPECT_DOUBLE_EQ(e[3], 4451310.0);
  EXPECT_DOUBLE_EQ(e[2], 470160.0);
  EXPECT_DOUBLE_EQ(e[1], 4437810.0);
  EXPECT_NEAR(lh.nodata_fraction(), 0.017, 0.002);  // README: 1.7 % nodata on warped edges
  const auto [lo, hi] = lh.elevation_range();
  EXPECT_NEAR(lo, 1950.375, 1e-3);
  EXPECT_NEAR(hi, 3283.291, 1e-3);

  const terrain::Dem ol = io::read_dem(real / "olinda_dem_utm25s.tif");
  EXPECT_NE(ol.geo.crs_name.find("UTM Zone 25, Southern Hemisphere"), std::string::npos)
      << ol.geo.crs_name;
  EXPECT_NEAR(ol.geo.extent()[0], 288776.25, 1e-3);
  EXPECT_NEAR(ol.geo.extent()[3], 9120760.75, 1e-3);
  EXPECT_EQ(ol.nodata_fraction(), 0.0);

  const terrain::Dem wgs = io::read_dem(real / "lefthand_creek_co_srtmgl3_wgs84.tif");
  EXPECT_EQ(wgs.geo.epsg.value_or(0), 32613);
  EXPECT_FALSE(wgs.reprojection_note.empty());
  // The reprojected extent covers the UTM version's area (within a cell).
  EXPECT_NEAR(wgs.geo.extent()[0], 453060.0, 200.0);
  EXPECT_NEAR(wgs.geo.extent()[3], 4451310.0, 200.0);
}

}  // namespace
