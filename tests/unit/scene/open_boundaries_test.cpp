// [[open_boundary]] tables and --inflow/--outflow: parsing, refusals, the inward side, record round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>

#include "sphflood/core/error.hpp"
#include "sphflood/scene/open_boundaries.hpp"
#include "sphflood/scene/scene.hpp"
#include "support/input_errors.hpp"
#include "support/scene_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood;
using boundaries::OpenBoundaryKind;

fs::path write_file(const std::string& name, const std::string& body) {
  return sphflood::testing::write_scene_file("sphflood_scene_open_boundaries_test", name, body);
}

std::string message_of(const std::function<void()>& f) { return sphflood::testing::input_error_of(f); }

// A 1000 m x 200 m DEM of 10 m cells, upper-left corner (500000, 4400200): local = map - (500000, 4400000).
terrain::GeoReference dem_geo() {
  terrain::GeoReference geo;
  geo.geotransform = {500000.0, 10.0, 0.0, 4400200.0, 0.0, -10.0};
  geo.width = 100;
  geo.height = 20;
  geo.set_origin_lower_left();
  return geo;
}

bool in_dem(const Vec2& local) { return local.x() >= 0 && local.x() <= 1000 && local.y() >= 0 && local.y() <= 200; }

TEST(SceneOpenBoundaries, ReadsTablesWithNumbersAndHydrographs) {
  write_file("hydrograph.csv", "time_s,discharge_m3s\n0,10\n600,50\n1200,10\n");
  const fs::path p = write_file("good.toml", R"(roughness = 0.03

[[open_boundary]]
name = "river"
kind = "inflow"
line = [[500000, 4400000], [500000, 4400200]]
discharge = "hydrograph.csv"
concentration = 0.5

[[open_boundary]]
kind = "outflow"
line = [[501000.0, 4400200.0], [501000.0, 4400000.0]]
depth = 1.5
layers = 3
)");
  scene::Scene sc;
  sc.load_file(p);  // the tables do not disturb the scene keys
  EXPECT_EQ(sc.number("roughness"), 0.03);
  const auto specs = scene::load_open_boundaries(p);
  ASSERT_EQ(specs.size(), 2u);
  EXPECT_EQ(specs[0].name, "river");
  EXPECT_EQ(specs[0].kind, OpenBoundaryKind::kInflow);
  ASSERT_TRUE(specs[0].discharge.is_table());
  EXPECT_EQ(specs[0].discharge.to_series().at(300.0), 30.0);
  EXPECT_EQ(specs[0].concentration.value, 0.5);
  EXPECT_EQ(specs[1].name, "open boundary 2");
  EXPECT_EQ(specs[1].kind, OpenBoundaryKind::kOutflow);
  EXPECT_EQ(specs[1].depth.value, 1.5);
  EXPECT_EQ(specs[1].layers, 3);

  // The record reads back to the same specs.
  const fs::path again = write_file("again.toml", scene::open_boundaries_to_toml(specs));
  const auto back = scene::load_open_boundaries(again);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].start, specs[0].start);
  EXPECT_EQ(back[0].end, specs[0].end);
  EXPECT_EQ(fs::weakly_canonical(back[0].discharge.csv), fs::weakly_canonical(specs[0].discharge.csv));
  EXPECT_EQ(back[1].depth.value, 1.5);
  EXPECT_EQ(back[1].layers, 3);
}

TEST(SceneOpenBoundaries, InwardSideFromTheDemOrTheInsidePoint) {
  const auto geo = dem_geo();
  // Written bottom -> top at the west edge: the domain (x > 0) is on the right, so it is flipped.
  auto in = scene::parse_inflow_flag("500000,4400000,500000,4400200,35,1");
  const auto b = scene::resolve_open_boundary(in, geo, in_dem, 10.0);
  EXPECT_NEAR(b.normal().x(), 1.0, 1e-15);
  EXPECT_NEAR(b.local(Vec2(50.0, 100.0)).x(), 50.0, 1e-12);  // 50 m inside
  // Written top -> bottom: already with the domain on the left.
  in.start = Vec2(500000, 4400200);
  in.end = Vec2(500000, 4400000);
  EXPECT_NEAR(scene::resolve_open_boundary(in, geo, in_dem, 10.0).normal().x(), 1.0, 1e-15);
  // A line across the middle has the domain on both sides: it needs `inside`.
  auto mid = scene::parse_outflow_flag("500500,4400000,500500,4400200");
  const std::string m = message_of([&] { scene::resolve_open_boundary(mid, geo, in_dem, 10.0); });
  EXPECT_NE(m.find("inside = [x, y]"), std::string::npos) << m;
  mid.inside = Vec2(500100.0, 4400100.0);  // the domain is west of it
  EXPECT_NEAR(scene::resolve_open_boundary(mid, geo, in_dem, 10.0).normal().x(), -1.0, 1e-15);
  // Outside the DEM, or shorter than a particle spacing: refused with the numbers.
  const auto far = scene::parse_outflow_flag("4400000,500000,4400000,500200");
  EXPECT_NE(message_of([&] { scene::resolve_open_boundary(far, geo, in_dem, 10.0); }).find("outside the DEM extent"),
            std::string::npos);
  const auto tiny = scene::parse_outflow_flag("500000,4400000,500000,4400005");
  EXPECT_NE(message_of([&] { scene::resolve_open_boundary(tiny, geo, in_dem, 10.0); }).find("shorter than"),
            std::string::npos);
}

TEST(SceneOpenBoundaries, EveryBadTableNamesFileLineAndProblem) {
  const std::string line = "line = [[500000, 4400000], [500000, 4400200]]\n";
  const struct {
    std::string body, expected;
  } cases[] = {
      {"kind = \"inflow\"\ndischarge = 5\n", "has no line"},
      {line + "discharge = 5\n", "has no kind"},
      {line + "kind = \"inlet\"\ndischarge = 5\n", "must be \"inflow\" or \"outflow\""},
      {line + "kind = \"inflow\"\ndischarg = 5\n", "did you mean 'discharge'"},
      {line + "kind = \"inflow\"\n", "needs a velocity or a discharge"},
      {line + "kind = \"inflow\"\ndischarge = 5\nvelocity = 1\n", "velocity"},
      {line + "kind = \"outflow\"\ndischarge = 5\n", "outflow"},
      {line + "kind = \"outflow\"\nconcentration = 1\n", "applies to an inflow only"},
      {line + "kind = \"inflow\"\ndischarge = \"missing.csv\"\n", "does not exist"},
      {line + "kind = \"inflow\"\ndischarge = 5\ndepth = -1\n", "negative"},
      {line + "kind = \"inflow\"\ndischarge = 5\nlayers = 0\n", "whole number from 1 to 8"},
      {line + "kind = \"inflow\"\ndischarge = 5\ndischarge_unit = \"litres\"\n", "per_width"},
      {"kind = \"inflow\"\ndischarge = 5\nline = [[500000, 4400000], [500000, 4400200], [500010, 4400300]]\n",
       "one straight segment"},
      {"kind = \"inflow\"\ndischarge = 5\nline = [[500000, 4400000], [500000, 4400000]]\n", "same point"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const fs::path p = write_file("bad" + std::to_string(++k) + ".toml", "[[open_boundary]]\n" + c.body);
    const std::string m = message_of([&] { scene::load_open_boundaries(p); });
    EXPECT_NE(m.find(c.expected), std::string::npos) << "case " << k << ": '" << c.expected << "' missing from: " << m;
    EXPECT_NE(m.find(p.string()), std::string::npos) << "case " << k << " does not name the file: " << m;
    EXPECT_NE(m.find("[[open_boundary]] #1"), std::string::npos) << "case " << k << ": " << m;
  }
  const fs::path not_tables = write_file("not_tables.toml", "open_boundary = 3\n");
  EXPECT_NE(message_of([&] { scene::load_open_boundaries(not_tables); }).find("array of tables"), std::string::npos);
}

TEST(SceneOpenBoundaries, FlagsParseAndRefuse) {
  const auto in = scene::parse_inflow_flag("1,2,3,4,5.5");
  EXPECT_EQ(in.kind, OpenBoundaryKind::kInflow);
  EXPECT_EQ(in.discharge.value, 5.5);
  EXPECT_FALSE(in.concentration.given);
  const auto out = scene::parse_outflow_flag("1,2,3,4,0.8");
  EXPECT_EQ(out.depth.value, 0.8);
  EXPECT_NE(message_of([] { scene::parse_inflow_flag("1,2,3,4"); }).find("got 4 items"), std::string::npos);
  EXPECT_NE(message_of([] { scene::parse_inflow_flag("1,2,3,4,x"); }).find("'x' for Q"), std::string::npos);
  EXPECT_NE(message_of([] { scene::parse_inflow_flag("1,2,3,4,5,-1"); }).find("negative"), std::string::npos);
  EXPECT_NE(message_of([] { scene::parse_outflow_flag("1,2,1,2"); }).find("same point"), std::string::npos);
}

}  // namespace
