// [[source]] tables and --source: parsing, every refusal's message, resolution, record round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/scene/sources.hpp"
#include "support/input_errors.hpp"
#include "support/scene_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood;
using scene::SourceShape;
using scene::SourceSpec;

fs::path write_scene(const std::string& name, const std::string& body) {
  return sphflood::testing::write_scene_file("sphflood_scene_sources_test", name, body);
}

std::string message_of(const std::function<void()>& f) { return sphflood::testing::input_error_of(f); }

// A 100 m x 50 m DEM of 10 m cells with its upper-left corner at (500000, 4400050).
terrain::GeoReference dem_geo() {
  terrain::GeoReference geo;
  geo.geotransform = {500000.0, 10.0, 0.0, 4400050.0, 0.0, -10.0};
  geo.width = 10;
  geo.height = 5;
  geo.set_origin_lower_left();
  return geo;
}

TEST(SceneSources, ReadsDiscPolygonMaskAndDefaults) {
  const fs::path p = write_scene("good.toml", R"(roughness = 0.04

[[source]]
name = "outfall"
x = 500010
y = 4400020.5
radius = 5.0
rate = 0.25
start = 10
end = 70

[[source]]
polygon = [[500000, 4400000], [500040, 4400000], [500020, 4400030]]

[[source]]
mask = "masks/spill.tif"
c0 = 3.5
start = 2.0

[bed]
kappa = 1.3
)");
  const auto specs = scene::load_sources(p);
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].name, "outfall");
  EXPECT_EQ(specs[0].shape, SourceShape::kDisc);
  EXPECT_EQ(specs[0].centre, Vec2(500010.0, 4400020.5));
  EXPECT_EQ(specs[0].radius, 5.0);
  EXPECT_TRUE(specs[0].continuous);
  EXPECT_EQ(specs[0].rate, 0.25);
  EXPECT_EQ(specs[0].start, 10.0);
  EXPECT_EQ(specs[0].end, 70.0);
  EXPECT_NE(specs[0].origin.find("line 3"), std::string::npos) << specs[0].origin;

  EXPECT_EQ(specs[1].name, "source 2");
  EXPECT_EQ(specs[1].shape, SourceShape::kPolygon);
  ASSERT_EQ(specs[1].polygon.size(), 3u);
  EXPECT_EQ(specs[1].polygon[2], Vec2(500020.0, 4400030.0));
  EXPECT_FALSE(specs[1].continuous);
  EXPECT_EQ(specs[1].c0, 1.0);  // the default
  EXPECT_EQ(specs[1].start, 0.0);

  EXPECT_EQ(specs[2].shape, SourceShape::kMask);
  EXPECT_EQ(specs[2].mask, (p.parent_path() / "masks/spill.tif").lexically_normal());
  EXPECT_EQ(specs[2].c0, 3.5);
  EXPECT_EQ(specs[2].start, 2.0);

  // The scene itself loads: `source` is not an unknown key, the other keys still apply.
  scene::Scene s;
  s.load_file(p);
  EXPECT_DOUBLE_EQ(s.number("bed.kappa"), 1.3);
  EXPECT_DOUBLE_EQ(s.number("roughness"), 0.04);
}

TEST(SceneSources, NoSourcesIsEmptyAndAContinuousEndDefaultsToTheRunEnd) {
  EXPECT_TRUE(scene::load_sources(write_scene("none.toml", "roughness = 0.04\n")).empty());
  const auto specs = scene::load_sources(
      write_scene("open.toml", "[[source]]\nx = 1\ny = 2\nradius = 3\nrate = 1\n"));
  ASSERT_EQ(specs.size(), 1u);
  EXPECT_TRUE(std::isinf(specs[0].end));
}

struct BadCase {
  const char* body;
  std::vector<const char*> expected;  // every piece must appear in the message
};

TEST(SceneSources, EveryBadTableNamesFileSourceLineAndProblem) {
  const std::vector<BadCase> cases{
      {"[[source]]\nx = 1\ny = 2\nradius = 3\n\n[[source]]\nx = 1\ny = 2\nradus = 3\n",
       {"[[source]] #2", "line 9", "unknown key 'radus'", "did you mean 'radius'"}},
      {"[[source]]\nx = 1\ny = 2\n", {"#1", "line 1", "no radius", "add radius"}},
      {"[[source]]\nx = 1\nradius = 2\n", {"needs both x and y", "add y"}},
      {"[[source]]\nx = 1\ny = 2\nradius = 3\nc0 = 1\nrate = 2\n", {"both c0", "rate", "keep one"}},
      {"[[source]]\nx = 1\ny = 2\nradius = 3\nrate = 2\nstart = 20\nend = 10\n",
       {"'end' (line 7)", "before start", "swap"}},
      {"[[source]]\nx = 1\ny = 2\nradius = 0\n", {"'radius' (line 4)", "must be > 0"}},
      {"[[source]]\nx = 1\ny = 2\nradius = -2.5\n", {"radius", "-2.5 m must be > 0"}},
      {"[[source]]\npolygon = [[0, 0], [1, 1]]\n", {"'polygon'", "2 vertices", "at least 3"}},
      {"[[source]]\npolygon = [[0, 0], [1, 1], [2, 2]]\n", {"zero area", "collinear"}},
      {"[[source]]\npolygon = [[0, 0], [1, 1], [2]]\n", {"vertex 3", "pair"}},
      {"[[source]]\nc0 = 2\n", {"no region", "polygon", "mask"}},
      {"[[source]]\nx = 1\ny = 2\nradius = 3\nmask = \"m.tif\"\n",
       {"a disc", "a mask", "one region"}},
      {"[[source]]\nx = 1\ny = 2\nradius = 3\nc0 = 1\nend = 5\n",
       {"'end'", "only to a continuous"}},
      {"[[source]]\nx = 1\ny = 2\nradius = 3\nrate = -1\n", {"'rate'", "must be >= 0"}},
      {"[[source]]\nx = \"1\"\ny = 2\nradius = 3\n", {"'x'", "must be a number in m"}},
      {"[[source]]\nx = 1\ny = 2\nradius = 3\nstart = -1\n", {"'start'", "must be >= 0"}},
      {"[[source]]\nx = 1\ny = 2\nradius = nan\n", {"'radius'", "finite"}},
      {"[source]\nx = 1\ny = 2\nradius = 3\n", {"array of tables", "[[source]]"}},
  };
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const fs::path p = write_scene("bad" + std::to_string(k) + ".toml", cases[k].body);
    const std::string message = message_of([&] { scene::load_sources(p); });
    ASSERT_FALSE(message.empty()) << "case " << k << " was accepted:\n" << cases[k].body;
    EXPECT_NE(message.find(p.string()), std::string::npos) << message;
    for (const char* piece : cases[k].expected)
      EXPECT_NE(message.find(piece), std::string::npos)
          << "case " << k << ": '" << piece << "' missing from: " << message;
  }
  EXPECT_NE(
      message_of([] { scene::load_sources("/nonexistent/scene.toml"); }).find("does not exist"),
      std::string::npos);
}

TEST(SceneSources, SourceFlag) {
  const SourceSpec s = scene::parse_source_flag("500100.5,4400050,25");
  EXPECT_EQ(s.shape, SourceShape::kDisc);
  EXPECT_EQ(s.centre, Vec2(500100.5, 4400050.0));
  EXPECT_EQ(s.radius, 25.0);
  EXPECT_EQ(s.c0, 1.0);
  EXPECT_FALSE(s.continuous);
  EXPECT_EQ(scene::parse_source_flag(" 1, 2 , 3, 0.5 ").c0, 0.5);
  EXPECT_EQ(scene::parse_source_flag("1e3,2,3").centre.x(), 1000.0);
  const std::vector<std::pair<std::string, std::string>> bad{
      {"1,2", "got 2 items"},           {"1,2,3,4,5", "got 5 items"},
      {"1,2,3,", "'' for c0"},          {"1,,3", "'' for y"},
      {"1,2,abc", "'abc' for r"},       {"1,2,3x", "'3x' for r"},
      {"1,2,0", "r = 0 m must be > 0"}, {"1,2,-3", "must be > 0"},
      {"1,2,3,-1", "c0 = -1"},          {"1,inf,3", "'inf' for y"},
      {"", "expected x,y,r"},
  };
  for (const auto& [text, piece] : bad) {
    const std::string message = message_of([&] { scene::parse_source_flag(text); });
    EXPECT_NE(message.find(piece), std::string::npos) << "'" << text << "': " << message;
    EXPECT_NE(message.find("e.g. --source"), std::string::npos) << message;
  }
}

TEST(SceneSources, ResolveToLocalFrameAndRefuseSourcesOutsideTheDem) {
  const terrain::GeoReference geo = dem_geo();  // local origin (500000, 4400000)
  auto specs = scene::load_sources(write_scene("resolve.toml", R"(
[[source]]
x = 500010
y = 4400020
radius = 5
[[source]]
polygon = [[499990, 4399990], [500020, 4399990], [500020, 4400010]]
rate = 2
end = 5
[[source]]
mask = "m.tif"
)"));
  int mask_calls = 0;
  const scene::MaskReader reader = [&](const fs::path& file) {
    ++mask_calls;
    EXPECT_EQ(file.filename(), "m.tif");
    transport::MaskGrid m;
    m.dx = m.dy = 10.0;
    m.nx = 10;
    m.ny = 5;
    m.inside.assign(50, 0);
    m.inside[2 * 10 + 3] = 1;  // cell (3, 2): local [30, 40) x [20, 30)
    return m;
  };
  const auto sources = scene::resolve_sources(specs, geo, reader);
  EXPECT_EQ(mask_calls, 1);
  ASSERT_EQ(sources.size(), 3u);
  EXPECT_TRUE(sources[0].region.contains(Vec2(10.0, 20.0)));
  EXPECT_TRUE(sources[0].region.contains(Vec2(14.9, 20.0)));
  EXPECT_FALSE(
      sources[0].region.contains(Vec2(510010.0, 4400020.0)));  // map coordinates are not local
  EXPECT_EQ(sources[0].kind, transport::SourceKind::kInstantaneous);
  EXPECT_EQ(sources[0].c0, 1.0);
  EXPECT_TRUE(sources[1].region.contains(Vec2(15.0, 0.0)));  // partly outside the DEM is fine
  EXPECT_EQ(sources[1].kind, transport::SourceKind::kContinuous);
  EXPECT_EQ(sources[1].rate, 2.0);
  EXPECT_EQ(sources[1].t1, 5.0);
  EXPECT_TRUE(sources[2].region.contains(Vec2(35.0, 25.0)));
  EXPECT_FALSE(sources[2].region.contains(Vec2(25.0, 25.0)));

  // A disc touching the extent only diagonally beyond the corner is outside; one reaching in is
  // not.
  SourceSpec corner = scene::parse_source_flag("500103,4400054,4.9");  // 5 m from the corner
  std::string message = message_of([&] { scene::resolve_sources({corner}, geo, {}); });
  EXPECT_NE(message.find("entirely outside"), std::string::npos) << message;
  EXPECT_NE(message.find("500103"), std::string::npos) << message;
  EXPECT_NE(message.find("--source 500103,4400054,4.9"), std::string::npos) << message;
  corner.radius = 5.1;
  EXPECT_EQ(scene::resolve_sources({corner}, geo, {}).size(), 1u);
  // Swapped x and y: the classic mistake.
  message = message_of(
      [&] { scene::resolve_sources({scene::parse_source_flag("4400020,500010,5")}, geo, {}); });
  EXPECT_NE(message.find("swapped"), std::string::npos) << message;
  // A polygon around the whole DEM meets it; one beside it does not.
  SourceSpec ring;
  ring.shape = SourceShape::kPolygon;
  ring.name = "ring";
  ring.polygon = {Vec2(499000, 4399000), Vec2(501000, 4399000), Vec2(500000, 4402000)};
  EXPECT_EQ(scene::resolve_sources({ring}, geo, {}).size(), 1u);
  ring.polygon = {Vec2(500200, 4400000), Vec2(500300, 4400000), Vec2(500250, 4400040)};
  EXPECT_NE(message_of([&] { scene::resolve_sources({ring}, geo, {}); }).find("source 'ring'"),
            std::string::npos);
  // A mask with no flagged cell is refused.
  const scene::MaskReader empty_reader = [](const fs::path&) {
    transport::MaskGrid m;
    m.dx = m.dy = 10.0;
    m.nx = m.ny = 1;
    m.inside = {0};
    return m;
  };
  EXPECT_NE(message_of([&] {
              scene::resolve_sources({specs[2]}, geo, empty_reader);
            }).find("no cell > 0"),
            std::string::npos);
  // A reader's refusal names the [[source]] it was for.
  const scene::MaskReader failing_reader = [](const fs::path& file) -> transport::MaskGrid {
    throw InputError("source mask '" + file.string() + "' does not exist");
  };
  message = message_of([&] { scene::resolve_sources({specs[2]}, geo, failing_reader); });
  EXPECT_NE(message.find("[[source]] #3"), std::string::npos) << message;
  EXPECT_NE(message.find("m.tif' does not exist"), std::string::npos) << message;
}

TEST(SceneSources, DocumentedExampleParses) {
  std::ifstream in(fs::path(SPHFLOOD_SOURCE_DIR) / "docs" / "scene_format.md");
  ASSERT_TRUE(in);
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string text = doc.str();
  const auto section = text.find("## Pollutant sources");
  ASSERT_NE(section, std::string::npos) << "docs/scene_format.md lost its [[source]] section";
  const auto begin = text.find("```toml\n", section);
  const auto end = text.find("```", begin + 8);
  ASSERT_NE(begin, std::string::npos);
  ASSERT_NE(end, std::string::npos);
  const auto specs =
      scene::load_sources(write_scene("doc_example.toml", text.substr(begin + 8, end - begin - 8)));
  ASSERT_EQ(specs.size(), 4u);
  EXPECT_TRUE(specs[0].continuous);
  EXPECT_EQ(specs[1].shape, SourceShape::kPolygon);
  EXPECT_TRUE(specs[2].spills());
  EXPECT_EQ(specs[2].spill_volume, 30.0);
  EXPECT_EQ(specs[3].shape, SourceShape::kMask);
  // The record reproduces the spill.
  const auto again = scene::load_sources(write_scene("doc_record.toml", scene::sources_to_toml(specs)));
  EXPECT_EQ(again[2].spill_volume, 30.0);
  EXPECT_EQ(again[2].c0, 2.0);
}

TEST(SceneSources, RecordReadsBackToTheSameSpecs) {
  const fs::path p = write_scene("record.toml", R"(
[[source]]
name = "odd \"name\""
x = 500010.123456789012
y = 4400020.1
radius = 0.1
rate = 0.3
start = 0.1
[[source]]
polygon = [[0.1, 0.2], [10.3, 0.2], [5.7, 9.9], [0.1, 0.2]]
c0 = 2.5
[[source]]
mask = "sub/../m.tif"
rate = 1e-7
start = 3
end = 4
)");
  const auto specs = scene::load_sources(p);
  ASSERT_EQ(specs[1].polygon.size(), 3u);  // the explicit closing vertex is dropped
  const std::string record = scene::sources_to_toml(specs);
  EXPECT_NE(record.find("[[source]]"), std::string::npos);
  // Appended to a resolved scene, the whole file still loads and gives the same sources.
  scene::Scene s;
  const fs::path again = write_scene("record_again.toml", s.to_toml("record") + record);
  scene::Scene loaded;
  loaded.load_file(again);
  const auto back = scene::load_sources(again);
  ASSERT_EQ(back.size(), specs.size());
  for (std::size_t k = 0; k < specs.size(); ++k) {
    EXPECT_EQ(back[k].name, specs[k].name);
    EXPECT_EQ(back[k].shape, specs[k].shape);
    EXPECT_EQ(back[k].centre, specs[k].centre);  // bit for bit
    EXPECT_EQ(back[k].radius, specs[k].radius);
    EXPECT_EQ(back[k].polygon, specs[k].polygon);
    if (specs[k].shape == SourceShape::kMask) {
      EXPECT_EQ(back[k].mask, fs::absolute(specs[k].mask).lexically_normal());
    }
    EXPECT_EQ(back[k].continuous, specs[k].continuous);
    EXPECT_EQ(back[k].c0, specs[k].c0);
    EXPECT_EQ(back[k].rate, specs[k].rate);
    EXPECT_EQ(back[k].start, specs[k].start);
    EXPECT_EQ(back[k].end, specs[k].end);
  }
  EXPECT_TRUE(std::isinf(back[0].end));
  EXPECT_EQ(back[0].name, "odd \"name\"");
  EXPECT_EQ(back[1].name, "source 2");
  EXPECT_EQ(scene::sources_to_toml({}), "");
}

}  // namespace
