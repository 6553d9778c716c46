// Scene: defaults, TOML loading, precedence, validation messages, resolved record, docs in sync.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>

#include "sphflood/core/error.hpp"
#include "sphflood/scene/scene.hpp"
#include "support/input_errors.hpp"
#include "support/scene_files.hpp"

namespace {

namespace fs = std::filesystem;
using sphflood::InputError;
using sphflood::scene::Scene;

fs::path write_scene(const std::string& name, const std::string& body) {
  return sphflood::testing::write_scene_file("sphflood_scene_test", name, body);
}

std::string message_of(const std::function<void()>& f) { return sphflood::testing::input_error_of(f); }

TEST(Scene, DefaultsForEveryKey) {
  const Scene s;
  EXPECT_DOUBLE_EQ(s.number("bed.kappa"), 1.2);
  EXPECT_DOUBLE_EQ(s.number("roughness"), 0.03);
  EXPECT_EQ(s.string("dem.geographic"), "reproject");
  EXPECT_EQ(s.origin("bed.kappa"), "default");
}

TEST(Scene, FileThenSetOverridesAndRelativePaths) {
  const fs::path p = write_scene("a.toml", "roughness = 0.05\n[dem]\nfile = \"sub/dem.tif\"\n[bed]\nkappa = 1.5\n");
  Scene s;
  s.load_file(p);
  EXPECT_DOUBLE_EQ(s.number("bed.kappa"), 1.5);
  EXPECT_DOUBLE_EQ(s.number("roughness"), 0.05);
  EXPECT_EQ(fs::path(s.string("dem.file")), (p.parent_path() / "sub/dem.tif").lexically_normal());
  s.apply_assignment("bed.kappa=2");
  EXPECT_DOUBLE_EQ(s.number("bed.kappa"), 2.0);  // an integer is accepted for a number
  EXPECT_EQ(s.origin("bed.kappa"), "--set bed.kappa");
  s.set("roughness", "n.tif", "--roughness");
  EXPECT_FALSE(s.is_number("roughness"));
  s.set("roughness", "0.04", "--roughness");
  EXPECT_TRUE(s.is_number("roughness"));
}

TEST(Scene, UnknownKeySuggestsNearestWithLine) {
  const fs::path p = write_scene("b.toml", "[bed]\nkappa = 1.5\nspacing = 20\n");
  const std::string m = message_of([&] { Scene().load_file(p); });
  EXPECT_NE(m.find("line 3"), std::string::npos) << m;
  EXPECT_NE(m.find("'bed.spacing'"), std::string::npos) << m;
  EXPECT_NE(m.find("did you mean 'bed.spacing_m'"), std::string::npos) << m;
  const std::string t = message_of([&] { Scene().load_file(write_scene("c.toml", "[dme]\nfile = \"x\"\n")); });
  EXPECT_NE(t.find("unknown scene key 'dme'"), std::string::npos) << t;
}

TEST(Scene, TypeRangeAndChoiceErrors) {
  EXPECT_NE(message_of([] { Scene().set("bed.kappa", "\"big\"", "--set"); }).find("must be a number"), std::string::npos);
  EXPECT_NE(message_of([] { Scene().set("bed.kappa", "-1", "--set"); }).find("outside"), std::string::npos);
  EXPECT_NE(message_of([] { Scene().set("roughness", "0", "--roughness"); }).find("outside (0, 1]"), std::string::npos);
  const std::string w = message_of([] { Scene().set("dem.geographic", "reprojct", "--set"); });
  EXPECT_NE(w.find("did you mean \"reproject\""), std::string::npos) << w;
  EXPECT_NE(message_of([] { Scene().apply_assignment("bed.kappa"); }).find("malformed --set"), std::string::npos);
  EXPECT_NE(message_of([] { Scene().apply_assignment("=1"); }).find("malformed --set"), std::string::npos);
  const fs::path bad = write_scene("d.toml", "[bed\nkappa = 1\n");
  EXPECT_NE(message_of([&] { Scene().load_file(bad); }).find("line 1"), std::string::npos);
}

TEST(Scene, ResolvedSceneReloadsToTheSameValues) {
  Scene s;
  s.set("bed.kappa", "1.75", "--set");
  s.set("dem.file", "/data/dem.tif", "--dem");
  s.set("roughness", "0.045", "--roughness");
  const fs::path out = fs::temp_directory_path() / "sphflood_scene_test" / "resolved.toml";
  s.write_resolved(out, "test record\nsecond line");
  Scene back;
  back.load_file(out);
  for (const auto& spec : sphflood::scene::schema()) {
    if (spec.type == sphflood::scene::KeyType::kPath && !s.string(spec.key).empty()) {
      EXPECT_EQ(back.string(spec.key), fs::absolute(s.string(spec.key)).lexically_normal().string())
          << spec.key;
    } else {
      EXPECT_EQ(back.string(spec.key), s.string(spec.key)) << spec.key;
    }
  }
}

TEST(Scene, EveryKeyIsDocumentedInSceneFormat) {
  std::ifstream in(fs::path(SPHFLOOD_SOURCE_DIR) / "docs" / "scene_format.md");
  ASSERT_TRUE(in) << "docs/scene_format.md is missing";
  std::stringstream doc;
  doc << in.rdbuf();
  // The generated table must be in the document verbatim (scripts/update_scene_docs.sh).
  EXPECT_NE(doc.str().find(sphflood::scene::schema_markdown()), std::string::npos)
      << "docs/scene_format.md is out of date: run scripts/update_scene_docs.sh";
  for (const auto& spec : sphflood::scene::schema()) {
    EXPECT_FALSE(spec.description.empty()) << spec.key;
    if (spec.type == sphflood::scene::KeyType::kNumber) {
      EXPECT_FALSE(spec.unit.empty()) << spec.key;
    }
  }
}

}  // namespace

// A type error names the unit only when the key has one.
TEST(SceneMessages, TypeErrorNamesTheUnitOnlyWhenThereIsOne) {
  const std::string unitless = message_of([] { sphflood::scene::Scene().set("bed.kappa", "\"abc\"", "--set"); });
  EXPECT_NE(unitless.find("must be a number, got the text \"abc\""), std::string::npos) << unitless;
  const std::string metres = message_of([] { sphflood::scene::Scene().set("fluid.spacing_m", "\"abc\"", "--set"); });
  EXPECT_NE(metres.find("must be a number in m, got the text \"abc\""), std::string::npos) << metres;
}
