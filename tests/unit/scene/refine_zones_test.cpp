// [[refine_zone]] tables: what they read, what they refuse, and that the record reads back.
#include <gtest/gtest.h>

#include "sphflood/scene/refine_zones.hpp"
#include "support/input_errors.hpp"
#include "support/scene_files.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::input_error_of;

std::filesystem::path scene_with(const std::string& name, const std::string& body) {
  return sphflood::testing::write_scene_file("sphflood_refine_zones_test", name, body);
}

TEST(RefineZones, ReadsPolygonsAndMasksWithTheirSmoothingLength) {
  const auto file = scene_with("zones.toml", R"(
[[refine_zone]]
name = "floodplain"
polygon = [[100.0, 0.0], [200.0, 0.0], [200.0, 50.0], [100.0, 50.0], [100.0, 0.0]]
h_m = 2.5

[[refine_zone]]
mask = "zone.tif"
h_m = 1
)");
  const auto zones = scene::load_refine_zones(file);
  ASSERT_EQ(zones.size(), 2u);
  EXPECT_EQ(zones[0].name, "floodplain");
  EXPECT_EQ(zones[0].polygon.size(), 4u);  // the closing vertex dropped
  EXPECT_DOUBLE_EQ(zones[0].h, 2.5);
  EXPECT_EQ(zones[1].name, "refine_zone 2");
  EXPECT_TRUE(zones[1].polygon.empty());
  EXPECT_EQ(zones[1].mask, file.parent_path() / "zone.tif");  // relative to the scene's folder
  EXPECT_DOUBLE_EQ(zones[1].h, 1.0);
}

TEST(RefineZones, ResolvesPolygonsToTheLocalFrameAndReadsBack) {
  const auto file = scene_with("local.toml", R"(
[[refine_zone]]
polygon = [[1000.25, 500.0], [1100.0, 500.0], [1050.0, 580.125]]
h_m = 0.3
)");
  const auto specs = scene::load_refine_zones(file);
  terrain::GeoReference geo;
  geo.geotransform = {1000.0, 1.0, 0.0, 600.0, 0.0, -1.0};
  geo.width = 200;
  geo.height = 200;
  geo.set_origin_lower_left();
  const auto zones = scene::resolve_refine_zones(specs, geo, {});
  ASSERT_EQ(zones.size(), 1u);
  EXPECT_DOUBLE_EQ(zones[0].h_target, 0.3);
  // A point inside in map coordinates is inside in local ones, one outside is outside.
  EXPECT_TRUE(zones[0].region.contains(geo.to_local(Vec2(1050.0, 520.0))));
  EXPECT_FALSE(zones[0].region.contains(geo.to_local(Vec2(1050.0, 590.0))));
  // The record reads back to the same numbers.
  const auto again = scene::load_refine_zones(scene_with("again.toml", scene::refine_zones_to_toml(specs)));
  ASSERT_EQ(again.size(), 1u);
  EXPECT_EQ(again[0].polygon, specs[0].polygon);
  EXPECT_EQ(again[0].h, specs[0].h);
  EXPECT_EQ(again[0].name, specs[0].name);
}

TEST(RefineZones, RefusesBadTablesNamingTheFix) {
  const auto error = [](const std::string& body) {
    return input_error_of([&] { scene::load_refine_zones(scene_with("bad.toml", "[[refine_zone]]\n" + body)); });
  };
  EXPECT_NE(error("h_m = 1\n").find("has no region"), std::string::npos);
  EXPECT_NE(error("polygon = [[0, 0], [1, 0], [0, 1]]\nmask = \"m.tif\"\nh_m = 1\n").find("both a polygon and a mask"),
            std::string::npos);
  EXPECT_NE(error("polygon = [[0, 0], [1, 0], [0, 1]]\n").find("has no h_m"), std::string::npos);
  EXPECT_NE(error("polygon = [[0, 0], [1, 0], [0, 1]]\nh_m = 0\n").find("must be > 0"), std::string::npos);
  EXPECT_NE(error("polygon = [[0, 0], [1, 1], [2, 2]]\nh_m = 1\n").find("collinear"), std::string::npos);
  EXPECT_NE(error("polygon = [[0, 0], [1, 0]]\nh_m = 1\n").find("3"), std::string::npos);
  const std::string unknown = error("polygon = [[0, 0], [1, 0], [0, 1]]\nh = 1\n");
  EXPECT_NE(unknown.find("h_m"), std::string::npos) << unknown;  // the suggestion
  EXPECT_NE(unknown.find("bad.toml"), std::string::npos) << unknown;
}

}  // namespace
