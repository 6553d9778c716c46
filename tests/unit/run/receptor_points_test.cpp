// Receptors as points (receptors.gpkg): a disc at its centre, a polygon at its area centroid,
// written and read back through OGR.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "sphflood/io/receptor_geopackage.hpp"
#include "sphflood/run/receptors.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"

namespace {

using namespace sphflood;
namespace fs = std::filesystem;

// An L of a 40 x 10 and a 10 x 20 m rectangle: area 600 m^2, centroid (25, 20) by the
// rectangles' area-weighted centres; a disc of 5 m; a point.
TEST(ReceptorPoints, DiscAtItsCentrePolygonAtItsCentroidWrittenAsAGeoPackage) {
  const terrain::Dem dem = terrain::Dem::from_function(130, 32, 2.0, [](double, double) { return 0.0; });
  const terrain::BedParticles bed(dem, terrain::Roughness{});
  const terrain::BedSampler sampler(bed);
  std::vector<scene::ReceptorSpec> specs(3);
  specs[0].name = "intake", specs[0].centre = Vec2(120.0, 20.0);
  specs[1].name = "pond", specs[1].shape = scene::ReceptorShape::kDisc, specs[1].centre = Vec2(160.0, 30.0);
  specs[1].radius = 5.0;
  specs[2].name = "reach", specs[2].shape = scene::ReceptorShape::kPolygon;
  specs[2].polygon = {Vec2(10, 10), Vec2(50, 10), Vec2(50, 20), Vec2(20, 20), Vec2(20, 40), Vec2(10, 40)};
  for (auto& s : specs) s.threshold = 0.5;
  const run::ReceptorMonitor monitor(specs, dem, dem.geo, sampler, 0.001);
  const std::vector<io::ReceptorPoint> points = monitor.points();
  ASSERT_EQ(points.size(), 3u);
  EXPECT_EQ(points[0].shape, "point");
  EXPECT_EQ(points[0].area, 0.0);
  EXPECT_EQ(points[1].shape, "disc");
  EXPECT_DOUBLE_EQ(points[1].area, M_PI * 25.0);
  EXPECT_EQ(points[1].x, 160.0);
  EXPECT_DOUBLE_EQ(points[2].area, 600.0);
  EXPECT_NEAR(points[2].x, 25.0, 1e-12);
  EXPECT_NEAR(points[2].y, 20.0, 1e-12);
  ASSERT_EQ(points[2].results.size(), 1u);  // one species, never reached
  EXPECT_FALSE(points[2].results[0].reached);

  const fs::path dir = fs::temp_directory_path() / ("sphflood_receptor_gpkg_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  io::write_receptor_geopackage(dir / "receptors.gpkg", dem.geo.crs_wkt, points);
  EXPECT_FALSE(fs::exists(dir / ".receptors.partial.gpkg"));
  GDALDataset* ds =
      static_cast<GDALDataset*>(GDALOpenEx((dir / "receptors.gpkg").c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr));
  ASSERT_NE(ds, nullptr);
  OGRLayer* layer = ds->GetLayerByName("receptors");
  ASSERT_NE(layer, nullptr);
  ASSERT_EQ(layer->GetFeatureCount(), 3);
  std::unique_ptr<OGRFeature> f;
  for (int k = 0; k < 3; ++k) f.reset(layer->GetNextFeature());
  EXPECT_STREQ(f->GetFieldAsString("name"), "reach");
  EXPECT_STREQ(f->GetFieldAsString("shape"), "polygon");
  EXPECT_DOUBLE_EQ(f->GetFieldAsDouble("area_m2"), 600.0);
  EXPECT_NEAR(f->GetGeometryRef()->toPoint()->getX(), 25.0, 1e-12);
  OGRLayer* results = ds->GetLayerByName("receptor_results");
  ASSERT_NE(results, nullptr);
  EXPECT_EQ(results->GetFeatureCount(), 3);
  GDALClose(ds);
  fs::remove_all(dir);
}

}  // namespace
