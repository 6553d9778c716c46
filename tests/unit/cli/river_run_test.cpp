// `sphflood run` with open boundaries and at rest: a river reach through an inflow and an
// outflow with closed balances, and a reservoir without a dam break that stays still.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood::testing;

// A straight river reach through open boundaries: 600 m x 100 m of 10 m cells falling 0.001
// eastwards, nodata banks (walls), n = 0.03, an initial depth of Manning's normal depth for
// q = 0.5 m^2/s, d_n = (q n / sqrt(S))^(3/5) = 0.63923 m; an inflow of Q = 50 m^3/s with C = 1 on
// the west edge (--inflow) and an outflow holding the normal depth on the east edge (--outflow;
// a free, zero-gradient outflow lets the reach draw down, measured 0.57 m at the outlet after
// 600 s: subcritical flow needs one downstream condition).
class River : public ::testing::Test {
 protected:
  static constexpr double kNormalDepth = 0.639230;
  void SetUp() override {
    dir_ = fresh_test_dir("river_");
    RasterSpec spec;
    spec.width = 60;
    spec.height = 14;
    spec.gt = {500000.0, 10.0, 0.0, 4400140.0, 0.0, -10.0};
    spec.has_nodata = true;
    const auto bank = [](int r) { return r < 2 || r >= 12; };
    write_raster(dir_ / "dem.tif", spec, [&](int c, int r) { return bank(r) ? -9999.0 : 100.0 - 0.001 * (c + 0.5) * 10.0; });
    write_raster(dir_ / "depth.tif", spec, [&](int, int r) { return bank(r) ? 0.0 : kNormalDepth; });
  }
  std::string args(const fs::path& out) const {
    return "--dem " + (dir_ / "dem.tif").string() + " --initial-depth " + (dir_ / "depth.tif").string() +
           " --roughness 0.03 --diffusion none --inflow 500000,4400020,500000,4400120,50,1"
           " --outflow 500600,4400120,500600,4400020,0.63923 --duration 600 --output-every 300 --quiet --out " + out.string();
  }
  fs::path dir_;
};

TEST_F(River, FlowsThroughOpenBoundariesWithClosedBalances) {
  const fs::path out = dir_ / "out";
  const CliResult r = run_cli(args(out));
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = read_summary(out);
  // Water and pollutant balances with the boundary terms close to round-off.
  EXPECT_LT(std::abs(j["water_mass_kg"]["relative_residual"].get<double>()), 1e-12);
  EXPECT_LT(std::abs(j["pollutant_mass_kg"]["relative_residual"].get<double>()), 1e-10);
  ASSERT_EQ(j["open_boundaries"].size(), 2u);
  const auto& in = j["open_boundaries"][0];
  const auto& outflow = j["open_boundaries"][1];
  EXPECT_EQ(in["kind"], "inflow");
  // The inflow delivered its 50 m^3/s (the particles follow the line flux with a lag of at most
  // the buffer strip, 2 x 10 m x 100 m x 0.64 m = 1280 m^3).
  EXPECT_NEAR(in["line_volume_m3"].get<double>(), 50.0 * 600.0, 1e-6 * 30000.0);
  EXPECT_NEAR(in["volume_in_m3"].get<double>(), 30000.0, 1300.0);
  EXPECT_GT(outflow["volume_out_m3"].get<double>(), 0.5 * 30000.0);
  EXPECT_EQ(in["last_regime"], "subcritical");
  // Mid-reach, the depth settles to the normal depth: the water starts at rest, and 1.2 % above
  // d_n is measured at 600 s (the library case that starts in uniform flow stays within 0.1 %,
  // tests/validation/open_channel_2d_test.cpp) - hence 2 %.
  const RasterData d = read_raster(out / "depth_t000600.tif");
  ASSERT_EQ(d.width, 60);
  double worst = 0.0;
  for (int row = 3; row < 11; ++row)
    for (int col = 20; col < 40; ++col) {
      const double v = d.values[static_cast<std::size_t>(row) * d.width + col];
      worst = std::max(worst, std::abs(v - kNormalDepth) / kNormalDepth);
    }
  std::printf("[ measured ] river reach: worst mid-reach depth error %.4f, in %.1f m3, out %.1f m3\n", worst,
              in["volume_in_m3"].get<double>(), outflow["volume_out_m3"].get<double>());
  EXPECT_LT(worst, 0.02);
  // The tracer entered with C = 1 and stays within [0, 1].
  const RasterData c = read_raster(out / "concentration_t000600.tif");
  double c_max = 0.0;
  for (float v : c.values)
    if (v != static_cast<float>(c.nodata)) {
      EXPECT_GE(v, 0.0f);
      c_max = std::max(c_max, static_cast<double>(v));
    }
  EXPECT_GT(c_max, 0.9);
  EXPECT_LE(c_max, 1.0 + 1e-6);
  // The record reruns the case: it holds both boundaries.
  std::ifstream resolved(out / "resolved_scene.toml");
  const std::string text((std::istreambuf_iterator<char>(resolved)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("kind = \"inflow\""), std::string::npos);
  EXPECT_NE(text.find("kind = \"outflow\""), std::string::npos);

  // Interrupted at 250 s and resumed: the same rasters, value for value.
  const fs::path b = dir_ / "b";
  ASSERT_EQ(run_cli(args(b) + " --set run.interrupt_after_s=250").code, 130);
  const CliResult resumed = run_cli("--resume " + b.string() + " --quiet");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(read_summary(out)["steps"], read_summary(b)["steps"]);
  for (const char* name : {"depth_t000600.tif", "concentration_t000600.tif", "max_depth.tif"}) {
    const RasterData ra = read_raster(out / name), rb = read_raster(b / name);
    ASSERT_EQ(ra.values.size(), rb.values.size()) << name;
    for (std::size_t k = 0; k < ra.values.size(); ++k) ASSERT_EQ(ra.values[k], rb.values[k]) << name << " cell " << k;
  }
}

TEST(RunAtRest, ReservoirWithoutDamBreakStaysStill) {
  // The sample reservoir's basin filled to 106 m (a closed lake): the depths are taken from the
  // solver's smoothed bed so the surface starts flat, and the blended pressure form (the balanced
  // one in still water) keeps it flat. Measured: |v| <= 4e-4 m/s and |d - d0| <= 2e-4 m at both gauges over 120 s (the
  // variational form gives 2-7 cm/s here); the bounds are ~5x the balanced values.
  const fs::path out = fresh_dir("run_at_rest") / "out";
  const CliResult r = run_cli("--dem " + (fs::path(SPHFLOOD_SOURCE_DIR) / "data_samples/reservoir/reservoir_dem.tif").string() +
                       " --water-level 106 --water-seed 460450,4440750 --source 460450,4440750,30 --duration 120"
                       " --output-every 30 --gauge c,460450,4440750 --gauge e,460600,4440750 --quiet --out " +
                       out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out / "gauges.csv");
  std::string line;
  std::map<std::string, double> d0;
  int rows = 0;
  while (std::getline(in, line)) {
    if (line.empty()) break;  // the summary block follows
    if (line[0] == '#' || line.rfind("time_s", 0) == 0) continue;
    std::stringstream s(line);
    std::string t, name, x, y, depth, speed, conc;
    std::getline(s, t, ',');
    std::getline(s, name, ',');
    std::getline(s, x, ',');
    std::getline(s, y, ',');
    std::getline(s, depth, ',');
    std::getline(s, speed, ',');
    const double d = std::stod(depth), v = speed.empty() ? 0.0 : std::stod(speed);
    if (!d0.count(name)) d0[name] = d;
    EXPECT_LT(v, 2e-3) << name << " t = " << t;
    EXPECT_NEAR(d, d0[name], 1e-3) << name << " t = " << t;
    EXPECT_GT(d, 1.0) << name;
    ++rows;
  }
  EXPECT_EQ(rows, 10);
}

}  // namespace
