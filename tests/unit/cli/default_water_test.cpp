// The headline command: a source with no water given fills its depression; runs that cannot fit
// the machine are refused before anything is allocated; `info --source` reports both.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using sphflood::testing::fresh_dir;
using sphflood::testing::run_cli;

std::string reservoir_dem() {
  return (fs::path(SPHFLOOD_SOURCE_DIR) / "data_samples/reservoir/reservoir_dem.tif").string();
}

TEST(DefaultWater, ReservoirHeadlineFillsTheBasinToItsPourLevel) {
  const fs::path out = fresh_dir("default_water_reservoir") / "out";
  const auto r = run_cli("--dem " + reservoir_dem() +
                             " --source 460450,4440750,40 --duration 2 --output-every 2 --quiet --out " + out.string(),
                         120);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = sphflood::testing::read_summary(out);
  EXPECT_EQ(j["status"], "completed");
  const auto& w = j["initial_water"];
  EXPECT_EQ(w["method"], "depression");
  EXPECT_NE(w["source"].get<std::string>().find("pour level"), std::string::npos);
  const double level = w["depression"]["level_m"].get<double>();
  // The basin floor is ~102 m and the valley floor at the dam site ~106 m (data_samples/reservoir).
  EXPECT_GT(level, 103.0);
  EXPECT_LT(level, 110.0);
  EXPECT_GT(w["depression"]["volume_m3"].get<double>(), 0.0);
  EXPECT_GT(w["particles"].get<long>(), 100);
  // The record reruns the case: the fill is written as the level it chose.
  std::ifstream in(out / "resolved_scene.toml");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("depression fill"), std::string::npos) << text.str();
  // info reports the same fill.
  const auto info = run_cli("info --dem " + reservoir_dem() + " --source 460450,4440750,40 --json --quiet", 60);
  ASSERT_EQ(info.code, 0) << info.output;
  const auto js = nlohmann::json::parse(info.output.substr(info.output.find('{')));
  EXPECT_TRUE(js["source_water"]["in_depression"].get<bool>());
  EXPECT_DOUBLE_EQ(js["source_water"]["depression"]["level_m"].get<double>(), level);
  EXPECT_DOUBLE_EQ(js["source_water"]["depression"]["volume_m3"].get<double>(),
                   w["depression"]["volume_m3"].get<double>());
  EXPECT_TRUE(js["source_water"]["memory_estimate"]["fits"].get<bool>());
}

TEST(DefaultWater, SourceOnASlopeIsRefusedUnlessALevelIsGiven) {
  const fs::path dir = fresh_dir("default_water_slope");
  sphflood::testing::RasterSpec spec;  // 20 x 10 cells of 10 m from (500000, 4399900)
  sphflood::testing::write_raster(dir / "dem.tif", spec, [](int c, int) { return 100.0 + 0.5 * c; });
  const std::string base = "--dem " + (dir / "dem.tif").string() + " --source 500105,4399950,15 --quiet";
  const auto r = run_cli(base + " --out " + (dir / "out").string(), 60);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("not in a depression"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--water-level"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--initial-depth"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  const auto info = run_cli("info --dem " + (dir / "dem.tif").string() + " --source 500105,4399950,15", 60);
  ASSERT_EQ(info.code, 0) << info.output;
  EXPECT_NE(info.output.find("not in a depression"), std::string::npos) << info.output;
  // A level the scene gives is named as the water a run uses, not asked for.
  const auto given = run_cli("info --dem " + (dir / "dem.tif").string() +
                                 " --source 500105,4399950,15 --set water.level=106 --quiet", 60);
  ASSERT_EQ(given.code, 0) << given.output;
  EXPECT_NE(given.output.find("water given    water.level = 106 m"), std::string::npos) << given.output;
  // With a level the same source runs.
  const auto ok = run_cli(base + " --water-level 106 --duration 1 --output-every 1 --out " + (dir / "out2").string(), 60);
  EXPECT_EQ(ok.code, 0) << ok.output;
}

TEST(DefaultWater, SpacingThatCannotFitIsRefusedQuicklyAndWritesNothing) {
  const fs::path out = fresh_dir("default_water_memory") / "out";
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_cli("--dem " + reservoir_dem() + " --source 460450,4440750,40 --spacing 0.001 --out " + out.string(),
                         30);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("would not fit"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("particles"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GB"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--spacing"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // Measured ~0.1 s (reading the DEM and the fill); 3 s leaves room for a loaded machine.
  EXPECT_LT(seconds, 3.0);
}

}  // namespace
