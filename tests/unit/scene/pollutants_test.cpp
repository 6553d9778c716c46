// [[pollutant]] tables: what they read, the species they resolve to (rates at the water
// temperature, daughters as indices), what they refuse, and that the record reads back.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "sphflood/scene/pollutants.hpp"
#include "sphflood/scene/receptors.hpp"
#include "sphflood/scene/sources.hpp"
#include "support/input_errors.hpp"
#include "support/scene_files.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::input_error_of;

std::filesystem::path scene_with(const std::string& name, const std::string& body) {
  return sphflood::testing::write_scene_file("sphflood_pollutants_test", name, body);
}

TEST(Pollutants, ReadsRatesHalfLivesArrheniusAndChains) {
  const auto file = scene_with("chain.toml", R"(
[[pollutant]]
name = "ammonia"
decay_rate_s = 2e-5
theta = 1.08
daughter = "nitrate"
yield = 3.6

[[pollutant]]
name = "nitrate"
unit = "mg/l"

[[pollutant]]
name = "tracer-131"
half_life_s = 3600
)");
  const auto specs = scene::load_pollutants(file);
  ASSERT_EQ(specs.size(), 3u);
  EXPECT_EQ(specs[0].daughter, "nitrate");
  EXPECT_EQ(specs[1].unit, "mg/l");
  EXPECT_DOUBLE_EQ(specs[2].decay_rate, std::numbers::ln2 / 3600.0);
  const auto species = scene::resolve_pollutants(specs, 10.0);
  ASSERT_EQ(species.size(), 3u);
  EXPECT_DOUBLE_EQ(species[0].decay_rate, 2e-5 * std::pow(1.08, -10.0));  // 10 degC below 20
  EXPECT_EQ(species[0].daughter, 1);
  EXPECT_EQ(species[0].yield, 3.6);
  EXPECT_EQ(species[1].decay_rate, 0.0);
  EXPECT_EQ(species[1].daughter, -1);
  EXPECT_EQ(scene::species_index(specs, "", "src"), 0u);
  EXPECT_EQ(scene::species_index(specs, "tracer-131", "src"), 2u);
  EXPECT_NE(input_error_of([&] { scene::species_index(specs, "benzene", "source 'x'"); }).find("they are: ammonia"),
            std::string::npos);
  // The record reads back to the same species.
  const auto again = scene_with("again.toml", scene::pollutants_to_toml(specs));
  const auto back = scene::resolve_pollutants(scene::load_pollutants(again), 10.0);
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(back[k].decay_rate, species[k].decay_rate);
    EXPECT_EQ(back[k].daughter, species[k].daughter);
    EXPECT_EQ(back[k].unit, species[k].unit);
  }
}

TEST(Pollutants, RefusesBadTablesNamingTheKey) {
  const auto error = [](const std::string& body) {
    return input_error_of([&] {
      scene::resolve_pollutants(scene::load_pollutants(scene_with("bad.toml", body)), 20.0);
    });
  };
  EXPECT_NE(error("[[pollutant]]\nunit = \"kg/m3\"\n").find("has no name"), std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a b\"\n").find("'name'"), std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a\"\ndecay_rate_s = 1e-4\nhalf_life_s = 10\n").find("both"),
            std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a\"\ndecay_rate_s = -1e-4\n").find("decay_rate_s"), std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a\"\nhalf_life_s = 0\n").find("half_life_s"), std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a\"\ntheta = 0\n").find("theta"), std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a\"\nyield = 0.5\n").find("needs a daughter"), std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a\"\nhalf_lfe_s = 10\n").find("half_life_s"), std::string::npos);
  // A daughter must be written after its parent (which also rules out cycles and itself).
  EXPECT_NE(error("[[pollutant]]\nname = \"b\"\n[[pollutant]]\nname = \"a\"\ndaughter = \"b\"\n")
                .find("write the daughter's [[pollutant]] table after its parent's"),
            std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a\"\ndaughter = \"a\"\n").find("daughter"), std::string::npos);
  EXPECT_NE(error("[[pollutant]]\nname = \"a\"\n[[pollutant]]\nname = \"a\"\n").find("second pollutant"),
            std::string::npos);
}

TEST(Pollutants, ReceptorThresholdsPerSpecies) {
  const auto file = scene_with("receptors.toml", R"(
[[receptor]]
name = "intake"
x = 1.0
y = 2.0
threshold_kg_m3 = 0.05
thresholds = {nitrate = 0.0113}
)");
  auto r = scene::load_receptors(file);
  ASSERT_EQ(r.size(), 1u);
  EXPECT_EQ(r[0].species_thresholds.at("nitrate"), 0.0113);
  scene::resolve_receptor_thresholds(r, 0.01, {"ammonia", "nitrate"});
  EXPECT_EQ(r[0].threshold, 0.05);
  // A threshold for a species the scene does not have is refused, naming the ones it has.
  auto copy = r;
  EXPECT_NE(input_error_of([&] { scene::resolve_receptor_thresholds(copy, 0.01, {"ammonia"}); }).find("they are: ammonia"),
            std::string::npos);
  // The record reads back with its per-species thresholds.
  const auto back = scene::load_receptors(scene_with("back.toml", scene::receptors_to_toml(r)));
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].species_thresholds, r[0].species_thresholds);
  EXPECT_NE(input_error_of([&] {
              scene::load_receptors(scene_with("bad.toml", "[[receptor]]\nname = \"a\"\nx = 1\ny = 2\nthresholds = {n = -1}\n"));
            }).find("must be a number > 0"),
            std::string::npos);
}

// The example of docs/scene_format.md reads as documented.
TEST(Pollutants, TheDocumentedExampleReads) {
  std::ifstream in(std::filesystem::path(SPHFLOOD_SOURCE_DIR) / "docs" / "scene_format.md");
  ASSERT_TRUE(in);
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string text = doc.str();
  const auto section = text.find("## Pollutant species");
  ASSERT_NE(section, std::string::npos) << "docs/scene_format.md lost its [[pollutant]] section";
  const auto begin = text.find("```toml\n", section), end = text.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const auto file = scene_with("doc_example.toml", text.substr(begin + 8, end - begin - 8));
  const auto specs = scene::load_pollutants(file);
  const auto species = scene::resolve_pollutants(specs, 12.0);
  ASSERT_EQ(species.size(), 2u);
  EXPECT_EQ(species[0].daughter, 1);
  EXPECT_NEAR(species[0].decay_rate, 2.3e-6 * std::pow(1.08, -8.0), 1e-20);
  const auto sources = scene::load_sources(file);
  ASSERT_EQ(sources.size(), 1u);
  EXPECT_EQ(scene::species_index(specs, sources[0].pollutant, sources[0].origin), 0u);
}

}  // namespace
