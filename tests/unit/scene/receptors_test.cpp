// [[receptor]] tables and --receptor: what they read, what they refuse, and that the record
// reads back bit for bit.
#include <gtest/gtest.h>

#include <cmath>

#include "sphflood/scene/receptors.hpp"
#include "support/input_errors.hpp"
#include "support/scene_files.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::input_error_of;

std::filesystem::path scene_with(const std::string& name, const std::string& body) {
  return sphflood::testing::write_scene_file("sphflood_receptors_test", name, body);
}

TEST(Receptors, ReadsPointsDiscsAndPolygonsWithTheirThresholds) {
  const auto file = scene_with("receptors.toml", R"(
[[receptor]]
name = "intake"
x = 500250.0
y = 4400100
threshold_kg_m3 = 0.05

[[receptor]]
name = "well field"
x = 500300.0
y = 4400120.0
radius = 25

[[receptor]]
name = "reach"
polygon = [[0.0, 0.0], [10.0, 0.0], [10.0, 5.0], [0.0, 0.0]]
)");
  auto r = scene::load_receptors(file);
  ASSERT_EQ(r.size(), 3u);
  EXPECT_EQ(r[0].shape, scene::ReceptorShape::kPoint);
  EXPECT_EQ(r[0].centre, Vec2(500250.0, 4400100.0));
  EXPECT_EQ(r[0].threshold, 0.05);
  EXPECT_EQ(r[1].shape, scene::ReceptorShape::kDisc);
  EXPECT_EQ(r[1].radius, 25.0);
  EXPECT_TRUE(std::isnan(r[1].threshold));  // the run's arrival threshold, below
  EXPECT_EQ(r[2].shape, scene::ReceptorShape::kPolygon);
  EXPECT_EQ(r[2].polygon.size(), 3u);  // the closing vertex dropped
  scene::resolve_receptor_thresholds(r, 0.02);
  EXPECT_EQ(r[0].threshold, 0.05);
  EXPECT_EQ(r[1].threshold, 0.02);
  // The record reads back to the same specs.
  const auto back = scene::load_receptors(scene_with("record.toml", scene::receptors_to_toml(r)));
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back[k].name, r[k].name);
    EXPECT_EQ(back[k].shape, r[k].shape);
    EXPECT_EQ(back[k].centre, r[k].centre);
    EXPECT_EQ(back[k].radius, r[k].radius);
    EXPECT_EQ(back[k].polygon, r[k].polygon);
    EXPECT_EQ(back[k].threshold, r[k].threshold);
  }
}

TEST(Receptors, RefusesBadTablesNamingTheKey) {
  const std::vector<std::pair<std::string, std::string>> cases{
      {"x = 1.0\ny = 2.0", "has no name"},
      {"name = \"a\"", "has no place"},
      {"name = \"a\"\nx = 1.0", "needs both x and y"},
      {"name = \"a\"\nx = 1.0\ny = 2.0\nradius = 0", "'radius'"},
      {"name = \"a\"\nx = 1.0\ny = 2.0\nthreshold_kg_m3 = -1", "'threshold_kg_m3'"},
      {"name = \"a\"\nx = 1.0\ny = 2.0\npolygon = [[0, 0], [1, 0], [0, 1]]", "both x, y and a polygon"},
      {"name = \"a\"\npolygon = [[0, 0], [1, 1], [2, 2]]", "collinear"},
      {"name = \"a\"\nx = 1.0\ny = 2.0\nthreshold = 1.0", "unknown key 'threshold'"},
  };
  int k = 0;
  for (const auto& [body, expect] : cases) {
    const auto file = scene_with("bad" + std::to_string(++k) + ".toml", "[[receptor]]\n" + body + "\n");
    const std::string message = input_error_of([&] { scene::load_receptors(file); });
    EXPECT_NE(message.find(expect), std::string::npos) << body << "\n" << message;
    EXPECT_NE(message.find("[[receptor]] #1"), std::string::npos) << message;
  }
}

TEST(Receptors, FlagIsANamedPointWithAnOptionalThreshold) {
  const auto a = scene::parse_receptor_flag("intake,500250,4400100");
  EXPECT_EQ(a.name, "intake");
  EXPECT_EQ(a.centre, Vec2(500250.0, 4400100.0));
  EXPECT_TRUE(std::isnan(a.threshold));
  EXPECT_EQ(scene::parse_receptor_flag("b,1,2,0.5").threshold, 0.5);
  for (const char* bad : {"500250,4400100", ",1,2", "a,1", "a,1,2,3,4", "a,1,x", "a,1,2,0"})
    EXPECT_NE(input_error_of([&] { scene::parse_receptor_flag(bad); }).find("--receptor"), std::string::npos) << bad;
  std::vector<scene::ReceptorSpec> twice{a, a};
  EXPECT_NE(input_error_of([&] { scene::resolve_receptor_thresholds(twice, 0.1); }).find("named 'intake'"),
            std::string::npos);
}

}  // namespace
