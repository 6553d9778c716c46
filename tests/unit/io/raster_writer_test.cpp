// Raster export: GeoTIFF options, georeferencing round trip, atomic write, QGIS style, gridding.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/io/dem_reader.hpp"
#include "sphflood/io/grid_interpolator.hpp"
#include "sphflood/io/raster_writer.hpp"
#include "support/raster_files.hpp"
#include "support/temp_dirs.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::fresh_dir;
using sphflood::testing::RasterSpec;
using sphflood::testing::write_raster;

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(RasterWriter, CrsAndGeotransformSurviveReadWriteRead) {
  const auto dir = fresh_dir("roundtrip");
  const std::filesystem::path real = std::filesystem::path(SPHFLOOD_TEST_DATA) / "real";
  for (const char* name : {"lefthand_creek_co_srtmgl3_utm13n_90m.tif", "olinda_dem_utm25s.tif"}) {
    const terrain::Dem dem = io::read_dem(real / name);
    io::RasterGrid grid = io::make_grid(dem.geo);
    for (std::size_t k = 0; k < grid.values.size(); ++k)
      grid.values[k] = dem.valid[k] ? static_cast<float>(dem.elevation[k]) : io::kNodata;
    const auto out = dir / (std::string("copy_") + name);
    io::write_geotiff(out, grid, {"elevation", "m"});
    const terrain::Dem back = io::read_dem(out);
    EXPECT_EQ(back.geo.geotransform, dem.geo.geotransform) << name;
    EXPECT_EQ(back.geo.epsg, dem.geo.epsg) << name;
    EXPECT_EQ(back.geo.crs_name, dem.geo.crs_name) << name;
    OGRSpatialReference a, b;
    a.importFromWkt(dem.geo.crs_wkt.c_str());
    b.importFromWkt(back.geo.crs_wkt.c_str());
    EXPECT_TRUE(a.IsSame(&b)) << name;
    EXPECT_EQ(back.valid, dem.valid) << name;
    for (std::size_t k = 0; k < dem.elevation.size(); ++k)
      if (dem.valid[k]) {
        ASSERT_EQ(back.elevation[k], static_cast<float>(dem.elevation[k]));
      }
  }
}

TEST(RasterWriter, WritesCompressedTiledFloat32WithNodataAndUnits) {
  const auto dir = fresh_dir("options");
  terrain::GeoReference geo;
  geo.width = 300;
  geo.height = 260;
  geo.geotransform = {1000.0, 2.0, 0.0, 5000.0, 0.0, -2.0};
  io::RasterGrid grid = io::make_grid(geo);
  for (std::size_t k = 0; k < grid.values.size(); ++k) grid.values[k] = k % 7 == 0 ? io::kNodata : 0.25f * (k % 11);
  const auto path = dir / "depth.tif";
  io::write_geotiff(path, grid, {"water depth", "m"});
  GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER);
  ASSERT_NE(ds, nullptr);
  GDALRasterBand* band = ds->GetRasterBand(1);
  EXPECT_EQ(band->GetRasterDataType(), GDT_Float32);
  int has = 0;
  EXPECT_EQ(band->GetNoDataValue(&has), io::kNodata);
  EXPECT_TRUE(has);
  EXPECT_STREQ(band->GetDescription(), "water depth");
  EXPECT_STREQ(band->GetUnitType(), "m");
  int bx = 0, by = 0;
  band->GetBlockSize(&bx, &by);
  EXPECT_EQ(bx, 256);
  EXPECT_EQ(by, 256);
  const char* compression = ds->GetMetadataItem("COMPRESSION", "IMAGE_STRUCTURE");
  ASSERT_NE(compression, nullptr);
  EXPECT_STREQ(compression, "DEFLATE");
  const char* predictor = ds->GetMetadataItem("PREDICTOR", "IMAGE_STRUCTURE");
  ASSERT_NE(predictor, nullptr);
  EXPECT_STREQ(predictor, "3");
  float v = 0;
  ASSERT_EQ(band->RasterIO(GF_Read, 3, 0, 1, 1, &v, 1, 1, GDT_Float32, 0, 0), CE_None);
  EXPECT_EQ(v, grid.values[3]);
  GDALClose(ds);
  // No temporary file is left behind.
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".partial"), std::string::npos);
}

// Every GeoTIFF is a Cloud-Optimized GeoTIFF: GDAL reports the COG layout (the ghost header
// and the IFDs before the data), 256 x 256 tiles at every level, overviews down to one tile
// with the band's nodata, and GDAL's own validator (python3-gdal) accepts it.
TEST(RasterWriter, WritesACloudOptimizedGeoTiffWithOverviews) {
  const auto dir = fresh_dir("cog");
  terrain::GeoReference geo;
  geo.width = 700;
  geo.height = 520;
  geo.geotransform = {500000.0, 5.0, 0.0, 4400000.0, 0.0, -5.0};
  OGRSpatialReference utm;
  utm.importFromEPSG(32613);
  char* wkt = nullptr;
  utm.exportToWkt(&wkt);
  geo.crs_wkt = wkt;
  CPLFree(wkt);
  io::RasterGrid grid = io::make_grid(geo);
  for (std::size_t k = 0; k < grid.values.size(); ++k) grid.values[k] = k % 5 == 0 ? io::kNodata : 0.01f * (k % 97);
  const auto path = dir / "concentration_t000001.500.tif";
  io::write_geotiff(path, grid, {"pollutant concentration", "kg m-3"});
  GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER);
  ASSERT_NE(ds, nullptr);
  const char* layout = ds->GetMetadataItem("LAYOUT", "IMAGE_STRUCTURE");
  ASSERT_NE(layout, nullptr);
  EXPECT_STREQ(layout, "COG");
  EXPECT_EQ(ds->GetSpatialRef()->GetAuthorityCode(nullptr), std::string("32613"));
  double gt[6];
  ds->GetGeoTransform(gt);
  EXPECT_EQ(std::vector<double>(gt, gt + 6), std::vector<double>(geo.geotransform.begin(), geo.geotransform.end()));
  GDALRasterBand* band = ds->GetRasterBand(1);
  EXPECT_STREQ(band->GetDescription(), "pollutant concentration");
  EXPECT_STREQ(band->GetUnitType(), "kg m-3");
  ASSERT_GE(band->GetOverviewCount(), 2);  // 350 x 260, 175 x 130: the last fits one tile
  for (int i = 0; i < band->GetOverviewCount(); ++i) {
    GDALRasterBand* o = band->GetOverview(i);
    int bx = 0, by = 0, has = 0;
    o->GetBlockSize(&bx, &by);
    EXPECT_EQ(bx, 256);
    EXPECT_EQ(by, 256);
    EXPECT_EQ(o->GetNoDataValue(&has), io::kNodata);
  }
  const GDALRasterBand* last = band->GetOverview(band->GetOverviewCount() - 1);
  EXPECT_LE(std::max(const_cast<GDALRasterBand*>(last)->GetXSize(), const_cast<GDALRasterBand*>(last)->GetYSize()), 256);
  GDALClose(ds);
  const std::string validate = "/usr/bin/python3 -c 'import osgeo_utils.samples.validate_cloud_optimized_geotiff' 2>/dev/null";
  if (std::system(validate.c_str()) != 0) GTEST_SKIP() << "python3-gdal's COG validator is not installed";
  const std::string run = "/usr/bin/python3 -m osgeo_utils.samples.validate_cloud_optimized_geotiff " + path.string();
  EXPECT_EQ(std::system(run.c_str()), 0) << run;
}

TEST(RasterWriter, FailureLeavesNothingUnderTheFinalName) {
  const auto dir = fresh_dir("failure");
  terrain::GeoReference geo;
  geo.width = 4;
  geo.height = 4;
  io::RasterGrid grid = io::make_grid(geo);
  EXPECT_ANY_THROW(io::write_geotiff(dir / "no_such_folder" / "x.tif", grid, {"x", "m"}));
  grid.values.pop_back();  // inconsistent size
  EXPECT_ANY_THROW(io::write_geotiff(dir / "bad.tif", grid, {"x", "m"}));
  EXPECT_TRUE(std::filesystem::is_empty(dir));
}

TEST(RasterWriter, RequestedResolutionStaysAlignedWithTheDem) {
  terrain::GeoReference geo;
  geo.width = 100;
  geo.height = 50;
  geo.geotransform = {2000.0, 10.0, 0.0, 9000.0, 0.0, -10.0};
  const io::RasterGrid g = io::make_grid(geo, 30.0);
  EXPECT_EQ(g.geo.width, 34);   // ceil(1000 / 30)
  EXPECT_EQ(g.geo.height, 17);  // ceil(500 / 30)
  EXPECT_DOUBLE_EQ(g.geo.geotransform[0], 2000.0);
  EXPECT_DOUBLE_EQ(g.geo.geotransform[3], 9000.0);
  EXPECT_DOUBLE_EQ(g.geo.geotransform[1], 30.0);
  EXPECT_DOUBLE_EQ(g.geo.geotransform[5], -30.0);
}

TEST(Qml, StyleSidecarHasPseudocolourRampOverTheRange) {
  const auto dir = fresh_dir("qml");
  io::write_qml(dir / "concentration_t000060.tif", io::ColourRamp::kConcentration, 0.0, 0.8);
  const std::string xml = read_text(dir / "concentration_t000060.qml");
  EXPECT_NE(xml.find("singlebandpseudocolor"), std::string::npos);
  EXPECT_NE(xml.find("minimumValue=\"0\""), std::string::npos);
  EXPECT_NE(xml.find("maximumValue=\"0.8\""), std::string::npos);
  EXPECT_NE(xml.find("<item"), std::string::npos);
  EXPECT_NE(xml.find("</qgis>"), std::string::npos);
  // The plume only: C below 0.1 % of the range is transparent; a depth ramp hides nothing.
  EXPECT_NE(xml.find("<pixelListEntry min=\"0\" max=\"0.0008\" percentTransparent=\"100\"/>"), std::string::npos);
  EXPECT_EQ(io::pseudocolour_pipe_xml(io::ColourRamp::kDepth, 0.0, 2.0).find("rasterTransparency"), std::string::npos);
}

TEST(Qml, HillshadeStyleAndThePipeReadBack) {
  const auto dir = fresh_dir("qml_hillshade");
  io::write_hillshade_qml(dir / "dem.tif");
  EXPECT_EQ(io::read_qml_pipe(dir / "dem.qml"), io::hillshade_pipe_xml().substr(2, io::hillshade_pipe_xml().size() - 3));
  EXPECT_NE(io::read_qml_pipe(dir / "dem.qml").find("type=\"hillshade\""), std::string::npos);
  EXPECT_THROW(io::read_qml_pipe(dir / "missing.qml"), Error);
}

TEST(GridInterpolator, ReproducesLinearFieldsInsideAndNodataOutside) {
  terrain::GeoReference geo;
  geo.width = 40;
  geo.height = 30;
  geo.geotransform = {0.0, 1.0, 0.0, 30.0, 0.0, -1.0};
  geo.set_origin_lower_left();
  // Particles on a 0.5 m lattice over x in [5, 25], y in [5, 20].
  std::vector<double> x, y, V, h, c, f;
  for (double px = 5.0; px <= 25.0; px += 0.5)
    for (double py = 5.0; py <= 20.0; py += 0.5) {
      x.push_back(px);
      y.push_back(py);
      V.push_back(0.25);
      h.push_back(0.6);
      c.push_back(0.7);
      f.push_back(2.0 + 0.1 * px - 0.05 * py);
    }
  const auto grids = io::interpolate_to_grid(geo, {x, y, V, h}, {c, f});
  ASSERT_EQ(grids.size(), 2u);
  // Shepard normalisation reproduces a constant exactly everywhere it has support.
  const std::size_t inside = grids[0].index(15, 15);  // pixel centre (15.5, 14.5)
  EXPECT_NEAR(grids[0].values[inside], 0.7f, 1e-6);
  // A linear field is reproduced where the particle cloud is symmetric about the pixel.
  EXPECT_NEAR(grids[1].values[inside], 2.0 + 0.1 * 15.5 - 0.05 * 14.5, 1e-5);
  // Pixels farther than 2h from every particle are nodata.
  EXPECT_EQ(grids[0].values[grids[0].index(1, 1)], io::kNodata);
  EXPECT_EQ(grids[0].values[grids[0].index(38, 15)], io::kNodata);
}

}  // namespace
