// The sphflood executable as a user runs it: exit codes, messages, and nothing written on failure.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using sphflood::testing::fresh_test_dir;
using sphflood::testing::RasterSpec;
using sphflood::testing::write_raster;

struct Result {
  int code = -1;
  std::string output;  // stdout and stderr together
  std::string out_only;
};

Result run(const std::string& args) {
  const sphflood::testing::CliStreams s = sphflood::testing::run_cli_streams(args);
  return {s.code, s.out + s.err, s.out};
}

bool nothing_written(const fs::path& out) { return !fs::exists(out) || fs::is_empty(out); }

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_test_dir("cli_");
    out_ = dir_ / "out";
    RasterSpec spec;
    spec.width = 40;
    spec.height = 30;
    write_raster(dir_ / "dem.tif", spec, [](int c, int r) { return 100.0 + 0.5 * c + 0.25 * r; });
  }
  fs::path dir_, out_;
};

TEST_F(Cli, HelpListsSubcommandsAndExitCodes) {
  const Result r = run("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.output.find("info"), std::string::npos);
  EXPECT_NE(r.output.find("Exit codes"), std::string::npos);
}

TEST_F(Cli, InfoWritesBedRastersJsonAndResolvedScene) {
  const Result r = run("info --dem " + (dir_ / "dem.tif").string() + " --out " + out_.string() + " --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.out_only);
  EXPECT_EQ(j["epsg"], 32613);
  EXPECT_EQ(j["width"], 40);
  EXPECT_NEAR(j["slope_m_per_m"]["median"].get<double>(), std::hypot(0.05, 0.025), 1e-6);
  for (const char* f : {"bed_elevation.tif", "bed_elevation.qml", "bed_slope.tif", "bed_slope.qml",
                        "info.json", "scene_resolved.toml"})
    EXPECT_TRUE(fs::exists(out_ / f)) << f;
}

TEST_F(Cli, MissingDemFile) {
  const Result r = run("info --dem " + (dir_ / "nope.tif").string() + " --out " + out_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("nope.tif"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("does not exist"), std::string::npos) << r.output;
  EXPECT_TRUE(nothing_written(out_));
}

TEST_F(Cli, TextFileNamedTif) {
  { std::ofstream(dir_ / "notes.tif") << "elevation notes, not a raster\n"; }
  const Result r = run("info --dem " + (dir_ / "notes.tif").string() + " --out " + out_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("notes.tif"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("not a raster"), std::string::npos) << r.output;
  EXPECT_TRUE(nothing_written(out_));
}

TEST_F(Cli, ZeroSizeRaster) {
  { std::ofstream(dir_ / "zero.tif"); }
  const Result r = run("info --dem " + (dir_ / "zero.tif").string() + " --out " + out_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("zero.tif"), std::string::npos) << r.output;
  EXPECT_TRUE(nothing_written(out_));
}

TEST_F(Cli, AllNodataDem) {
  RasterSpec spec;
  spec.has_nodata = true;
  write_raster(dir_ / "void.tif", spec, [](int, int) { return -9999.0; });
  const Result r = run("info --dem " + (dir_ / "void.tif").string() + " --out " + out_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("void.tif"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("no valid cells"), std::string::npos) << r.output;
  EXPECT_TRUE(nothing_written(out_));
}

TEST_F(Cli, RoughnessNotPositive) {
  Result r = run("info --dem " + (dir_ / "dem.tif").string() + " --roughness 0 --out " + out_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("roughness"), std::string::npos) << r.output;
  EXPECT_TRUE(nothing_written(out_));
  RasterSpec spec;
  spec.width = 40;
  spec.height = 30;
  write_raster(dir_ / "n.tif", spec, [](int c, int) { return c == 5 ? 0.0 : 0.03; });
  r = run("info --dem " + (dir_ / "dem.tif").string() + " --roughness " + (dir_ / "n.tif").string() +
          " --out " + out_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("n.tif"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("col 5"), std::string::npos) << r.output;
  EXPECT_TRUE(nothing_written(out_));
}

TEST_F(Cli, UnknownSceneKeySuggestsTheNearest) {
  {
    std::ofstream s(dir_ / "scene.toml");
    s << "[dem]\nfile = \"dem.tif\"\n\n[bed]\nkapa = 1.5\n";
  }
  const Result r = run("info --scene " + (dir_ / "scene.toml").string() + " --out " + out_.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("bed.kapa"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean 'bed.kappa'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("line 5"), std::string::npos) << r.output;
  EXPECT_TRUE(nothing_written(out_));
}

TEST_F(Cli, SceneFileWithRelativeDemPathAndSetOverride) {
  {
    std::ofstream s(dir_ / "scene.toml");
    s << "[dem]\nfile = \"dem.tif\"\n\n[bed]\nkappa = 1.5\n";
  }
  const Result r = run("info --scene " + (dir_ / "scene.toml").string() + " --set bed.kappa=2.0 --json");
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.out_only);
  EXPECT_DOUBLE_EQ(j["bed"]["kappa"].get<double>(), 2.0);
}

TEST_F(Cli, MalformedSet) {
  for (const char* bad : {"bed.kappa", "=3", "bed.kappa=", "bed.kappa=abc", "nosuchkey=1"}) {
    const Result r = run("info --dem " + (dir_ / "dem.tif").string() + " --set " + bad +
                         " --out " + out_.string());
    EXPECT_EQ(r.code, 2) << bad << "\n" << r.output;
    EXPECT_NE(r.output.find("error"), std::string::npos) << bad;
    EXPECT_TRUE(nothing_written(out_)) << bad;
  }
}

TEST_F(Cli, UnknownOptionIsUsageError) {
  const Result r = run("info --dme x.tif");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.output.find("--help"), std::string::npos) << r.output;
}

TEST_F(Cli, InfoOnEveryRealDemPrintsCrsAndExtent) {
  const fs::path real = fs::path(SPHFLOOD_TEST_DATA) / "real";
  struct Case {
    const char* file;
    const char* crs;
    double min_x, max_y;
  };
  for (const Case& c : {Case{"lefthand_creek_co_srtmgl3_utm13n_90m.tif", "EPSG:32613", 453060, 4451310},
                        Case{"olinda_dem_utm25s.tif", "UTM Zone 25, Southern Hemisphere", 288776.25, 9120760.75},
                        Case{"lefthand_creek_co_srtmgl3_wgs84.tif", "EPSG:32613", 453000, 4451400}}) {
    const Result r = run("info --dem " + (real / c.file).string());
    ASSERT_EQ(r.code, 0) << c.file << r.output;
    EXPECT_NE(r.output.find(c.crs), std::string::npos) << c.file << "\n" << r.output;
    const Result j = run("--quiet info --json --dem " + (real / c.file).string());
    const auto js = nlohmann::json::parse(j.out_only);
    EXPECT_NEAR(js["extent"]["min_x"].get<double>(), c.min_x, 300.0) << c.file;
    EXPECT_NEAR(js["extent"]["max_y"].get<double>(), c.max_y, 300.0) << c.file;
  }
}

}  // namespace
