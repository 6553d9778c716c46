// `sphflood --dem F --source X,Y,R,C0 --spill-volume V | --spill-rate Q,T`: a spill on dry ground
// that brings its own liquid, end to end on a plane slope written with GDAL; the refusals of a dry
// source without liquid and of bad spill inputs; `info` reporting the spill.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using sphflood::testing::read_raster;
using sphflood::testing::read_summary;
using sphflood::testing::run_cli;

constexpr double kRho = 1000.0;  // kg/m^3, the run's water density
// The ledger sums a few hundred particle masses: round-off below 1e-12 relative.
constexpr double kRoundOff = 1e-12;

class Spill : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = sphflood::testing::fresh_test_dir("spill_");
    // 40 x 20 cells of 2 m from (500000, 4399960): a plane falling 5 % towards +x (east).
    sphflood::testing::RasterSpec spec;
    spec.width = 40;
    spec.height = 20;
    spec.gt = {500000.0, 2.0, 0.0, 4400000.0, 0.0, -2.0};
    sphflood::testing::write_raster(dir_ / "slope.tif", spec, [](int c, int) { return 100.0 - 0.1 * c; });
  }
  // A 1 m lattice on the 2 m cells: at the DEM's 2 m a 5 m disc holds 16 particles, and a thin
  // front of so few leaves single particles behind whose h runs away (removed, counted).
  std::string dem() const { return "--dem " + (dir_ / "slope.tif").string() + " --set fluid.spacing_m=1"; }
  std::string source() const { return " --source 500016,4399980,5,2.5"; }

  // Depth-weighted x of a depth raster written by the run.
  static double centroid_x(const fs::path& tif) {
    const auto r = read_raster(tif);
    double dx = 0.0, d = 0.0;
    for (int row = 0; row < r.height; ++row)
      for (int col = 0; col < r.width; ++col) {
        const float v = r.values[static_cast<std::size_t>(row) * r.width + col];
        if (!(v > 0.0f) || v == static_cast<float>(r.nodata)) continue;
        dx += v * (r.gt[0] + (col + 0.5) * r.gt[1]);
        d += v;
      }
    return dx / d;
  }

  fs::path dir_;
};

TEST_F(Spill, VolumeOnADrySlopeIsInTheLedgerExactlyAndRunsDownhill) {
  const fs::path out = dir_ / "out";
  const auto r = run_cli(dem() + source() + " --spill-volume 20 --duration 20 --output-every 10 --quiet --out " +
                             out.string(), 120);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = read_summary(out);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_EQ(j["initial_water"]["method"], "dry");
  const auto& w = j["water_mass_kg"];
  EXPECT_EQ(w["initial"].get<double>(), 0.0);
  EXPECT_NEAR(w["in"].get<double>(), kRho * 20.0, kRoundOff * kRho * 20.0);
  EXPECT_NEAR(w["final"].get<double>(), kRho * 20.0, kRoundOff * kRho * 20.0);
  EXPECT_EQ(w["removed"].get<double>(), 0.0);  // so all of it is still in the domain
  const auto& p = j["pollutant_mass_kg"];
  EXPECT_NEAR(p["spilled"].get<double>(), 2.5 * 20.0, kRoundOff * 50.0);
  EXPECT_NEAR(p["in_domain"].get<double>(), 2.5 * 20.0, kRoundOff * 50.0);
  EXPECT_NEAR(p["relative_residual"].get<double>(), 0.0, kRoundOff);
  ASSERT_EQ(j["spills"].size(), 1u);
  EXPECT_EQ(j["spills"][0]["kind"], "volume");
  EXPECT_NEAR(j["spills"][0]["volume_in_m3"].get<double>(), 20.0, kRoundOff * 20.0);
  // The front runs downslope: the depth-weighted centroid moves east of the disc's centre
  // (500016 m). 4 m (two cells) is well beyond the symmetric spreading of a still disc.
  const double x0 = centroid_x(out / "depth_t000000.tif"), x1 = centroid_x(out / "depth_t000020.tif");
  EXPECT_LT(std::abs(x0 - 500016.0), 5.0);  // on the disc (the grid samples the disc's SPH edge)
  EXPECT_GT(x1, x0 + 4.0);
  // The record reruns the spill.
  std::ifstream in(out / "resolved_scene.toml");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("spill_volume_m3 = 20"), std::string::npos) << text.str();
}

TEST_F(Spill, RateInterruptedDuringTheReleaseResumesToTheSameRasters) {
  const std::string base = dem() + source() + " --spill-rate 0.5,12 --duration 16 --output-every 4 --quiet";
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(run_cli(base + " --out " + a.string(), 120).code, 0);
  const auto ja = read_summary(a);
  EXPECT_NEAR(ja["water_mass_kg"]["final"].get<double>(), kRho * 6.0, kRoundOff * kRho * 6.0);
  EXPECT_NEAR(ja["pollutant_mass_kg"]["in_domain"].get<double>(), 2.5 * 6.0, kRoundOff * 15.0);
  const auto stopped = run_cli(base + " --out " + b.string() + " --set run.interrupt_after_s=6", 120);
  ASSERT_EQ(stopped.code, 130) << stopped.output;
  const auto resumed = run_cli("--resume " + b.string() + " --quiet", 120);
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(read_summary(b)["steps"], ja["steps"]);
  for (const char* name : {"depth_t000008.tif", "concentration_t000016.tif", "depth_t000016.tif"}) {
    const auto ra = read_raster(a / name), rb = read_raster(b / name);
    ASSERT_EQ(ra.values.size(), rb.values.size()) << name;
    for (std::size_t k = 0; k < ra.values.size(); ++k) ASSERT_EQ(ra.values[k], rb.values[k]) << name << " cell " << k;
  }
}

TEST_F(Spill, DrySourceWithoutLiquidNamesBothOptionsAndTheDepressionRule) {
  const auto r = run_cli(dem() + source() + " --out " + (dir_ / "out").string(), 60);
  EXPECT_EQ(r.code, 2) << r.output;
  for (const char* words : {"--spill-volume", "--spill-rate", "depression", "pour level", "--water-level"})
    EXPECT_NE(r.output.find(words), std::string::npos) << words << " in: " << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Spill, BadSpillInputsStopBeforeAnythingIsWritten) {
  const fs::path out = dir_ / "out";
  const struct {
    std::string args, words;
  } cases[] = {
      {source() + " --spill-volume -3", "must be > 0"},
      {source() + " --spill-rate 0.5", "duration T is missing"},
      {source() + " --spill-volume 3 --spill-rate 0.5,10", "give one"},
      {" --spill-volume 3", "exactly one"},
      {" --source 500002,4399980,5 --spill-volume 3", "reaches past the DEM extent"},
      {" --source 500016,4399980,0.4 --spill-volume 3", "holds no point"},
  };
  for (const auto& c : cases) {
    const auto r = run_cli(dem() + c.args + " --out " + out.string(), 60);
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.output;
    EXPECT_NE(r.output.find(c.words), std::string::npos) << c.args << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // The scene file's [[source]] keys: a rate needs its duration.
  std::ofstream(dir_ / "scene.toml") << "[[source]]\nx = 500016.0\ny = 4399980.0\nradius = 5.0\nspill_rate_m3_s = 0.5\n";
  const auto r = run_cli(dem() + " --scene " + (dir_ / "scene.toml").string() + " --out " + out.string(), 60);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("spill_duration_s"), std::string::npos) << r.output;
}

TEST_F(Spill, SceneFileSpillRunsLikeTheFlags) {
  std::ofstream(dir_ / "scene.toml") << "[[source]]\nx = 500016.0\ny = 4399980.0\nradius = 5.0\nc0 = 2.5\n"
                                        "spill_rate_m3_s = 0.5\nspill_duration_s = 4.0\n";
  const fs::path out = dir_ / "out";
  const auto r = run_cli(dem() + " --scene " + (dir_ / "scene.toml").string() +
                             " --duration 6 --output-every 3 --quiet --out " + out.string(), 120);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = read_summary(out);
  EXPECT_NEAR(j["water_mass_kg"]["final"].get<double>(), kRho * 2.0, kRoundOff * kRho * 2.0);
  EXPECT_EQ(j["spills"][0]["kind"], "rate");
}

TEST_F(Spill, InfoReportsTheSpillCase) {
  const auto r = run_cli("info " + dem() + source() + " --spill-volume 20", 60);
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_NE(r.output.find("the source's own liquid"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("20 m3"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("50 kg of pollutant"), std::string::npos) << r.output;
  const auto js = run_cli("info " + dem() + source() + " --spill-rate 0.5,60 --json --quiet", 60);
  ASSERT_EQ(js.code, 0) << js.output;
  const auto j = nlohmann::json::parse(js.output.substr(js.output.find('{')));
  EXPECT_EQ(j["source_water"]["spill"]["kind"], "rate");
  EXPECT_DOUBLE_EQ(j["source_water"]["spill"]["volume_m3"].get<double>(), 30.0);
}

}  // namespace
