// `sphflood run` with the refine.* keys: splits reported per output interval in summary.json,
// balances closed, and bad refine values refused (exit 2) before anything is written.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"
#include "support/temp_dirs.hpp"
#include "support/valley_scene.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood::testing;

using Result = CliResult;
Result run(const std::string& args, const fs::path& log) { return run_cli(args, 0, log); }

// A dam break down the valley of support/valley_scene.hpp (5 m cells; run_test.cpp adds a
// building): 100.5 m of water behind a dam at x = 500150 m that fails at t = 0.
class RefineRun : public ::testing::Test {
 protected:
  void SetUp() override {
    // One folder per test: ctest runs the tests of this file in parallel.
    dir_ = fresh_test_dir("refine_run_");
    write_valley_dem(dir_);
  }
  std::string base(const std::string& times = "--duration 30 --output-every 10") const {
    return "--dem " + (dir_ / "dem.tif").string() + kValleyReservoirFlags +
           " --source 500120,4400100,20,2 " + times + " --quiet"
           " --set output.particles=false --set output.quicklooks=false";
  }
  fs::path dir_;
};

// h0 = 6 m (5 m cells, kappa 1.2): particles thinned by a sixth split (measured: 164 splits by
// 30 s, 64, 48 and 52 per 10 s interval).
TEST_F(RefineRun, ReportsSplitsPerOutputIntervalWithClosedBalances) {
  const fs::path out = dir_ / "out";
  const Result r = run(base() + " --set refine.enabled=true --set refine.criterion=absolute --set refine.h_max_m=6.5 --out " + out.string(),
                       dir_ / "log.txt");
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out / "summary.json");
  const auto j = nlohmann::json::parse(in);
  const auto& refinement = j.at("refinement");
  const auto& per = refinement.at("per_output");
  ASSERT_EQ(per.size(), j.at("outputs_s").size());  // t = 0, 10, 20, 30 s
  double splits = 0.0;
  for (const auto& interval : per) splits += interval.at("splits").get<double>();
  EXPECT_GT(splits, 0.0);
  EXPECT_EQ(splits, refinement.at("splits").get<double>());
  EXPECT_EQ(per[0].at("splits").get<double>(), 0.0);  // nothing before the first step
  EXPECT_GT(j["particles"]["final"].get<double>(), j["particles"]["initial"].get<double>());
  // The same tolerances as the run without refinement (tests/unit/cli/run_test.cpp).
  EXPECT_LT(std::abs(j["water_mass_kg"]["relative_residual"].get<double>()), 1e-12);
  EXPECT_LT(std::abs(j["pollutant_mass_kg"]["relative_residual"].get<double>()), 1e-10);
}

// A [[refine_zone]] polygon over the reservoir (x 500000-500100 m, map coordinates) asking for
// h 4 m < h0 = 6 m splits the water inside it at the first step; the same polygon moved to the
// dry end of the valley splits nothing. The resolved scene carries the table.
TEST_F(RefineRun, SplitsInsideARefineZonePolygonOnly) {
  const auto run_with = [&](const std::string& name, double x0, double x1) {
    const fs::path scene = dir_ / (name + ".toml");
    std::ofstream(scene) << "[refine]\nenabled = true\ncriterion = \"none\"\n\n[[refine_zone]]\nname = \"" << name
                         << "\"\npolygon = [[" << x0 << ", 4400050.0], [" << x1 << ", 4400050.0], [" << x1
                         << ", 4400150.0], [" << x0 << ", 4400150.0]]\nh_m = 4.0\n";
    const fs::path out = dir_ / name;
    const Result r = run(base("--duration 2 --output-every 1") + " --scene " + scene.string() + " --out " + out.string(),
                         dir_ / "log.txt");
    EXPECT_EQ(r.code, 0) << r.output;
    std::ifstream in(out / "summary.json");
    const auto j = nlohmann::json::parse(in);
    std::ifstream resolved(out / "resolved_scene.toml");
    const std::string text((std::istreambuf_iterator<char>(resolved)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("[[refine_zone]]"), std::string::npos);
    EXPECT_NE(text.find("name = '" + name + "'"), std::string::npos);
    return j.at("refinement").at("splits").get<long>();
  };
  EXPECT_GT(run_with("reservoir", 500010.0, 500090.0), 0);
  EXPECT_EQ(run_with("dry_end", 500300.0, 500390.0), 0);
}

TEST_F(RefineRun, RefusesBadRefineValuesBeforeWritingAnything) {
  struct Case {
    std::string set, expected;
  };
  for (const Case& c : {Case{"--set refine.enabled=true --set refine.criterion=absolute", "refine.h_max_m"},
                        Case{"--set refine.enabled=true --set refine.criterion=none", "refine.zones"},
                        Case{"--set refine.enabled=true --set refine.zones=1,2,3", "refine.zones"},
                        Case{"--set refine.merge_factor=0.8", "refine.merge_factor"}}) {
    const fs::path out = dir_ / "bad";
    const Result r = run(base() + " " + c.set + " --out " + out.string(), dir_ / "log.txt");
    EXPECT_EQ(r.code, 2) << c.set << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expected), std::string::npos) << c.set << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out / "summary.json")) << c.set;
  }
}

}  // namespace
