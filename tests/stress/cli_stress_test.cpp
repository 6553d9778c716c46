// Stability suite (issue 8) through `sphflood run` end to end: a DEM with NaN and +-inf cells
// (handled as nodata), and CFL = 5, built to fail (exit code 3, a diagnosis, summary "failed",
// no NaN in any raster written, no hang).
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"
#include "support/valley_scene.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood::testing;

using Result = CliResult;
using Raster = RasterData;
// Under `timeout`, so that a hang fails the test instead of the suite.
Result run(const std::string& args, int timeout_s = 120) { return run_cli(args, timeout_s); }
Raster read(const fs::path& path) { return read_raster(path); }
nlohmann::json summary(const fs::path& out) { return read_summary(out); }

// Every GeoTIFF in `out` holds finite values only (nodata is -9999, never NaN or inf).
void expect_finite_rasters(const fs::path& out, std::size_t& count) {
  count = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() != ".tif") continue;
    ++count;
    const Raster r = read(e.path());
    ASSERT_FALSE(r.values.empty()) << e.path();
    for (std::size_t k = 0; k < r.values.size(); ++k)
      ASSERT_TRUE(std::isfinite(r.values[k])) << e.path().filename() << " cell " << k;
  }
}

// The valley of support/valley_scene.hpp with nodata allowed: 5 m cells falling to the east with
// parabolic sides, a reservoir filled to 100.5 m behind a dam at x = 500150 m, a source in it.
constexpr int kWidth = 80, kHeight = 40;

std::string base(const fs::path& dem, const std::string& duration, const std::string& every) {
  return "--dem " + dem.string() + kValleyReservoirFlags +
         " --source 500120,4400100,20,2 --duration " + duration + " --output-every " + every + " --quiet";
}

RasterSpec valley_with_nodata() {
  RasterSpec spec = valley_spec();
  spec.has_nodata = true;
  return spec;
}

// NaN, +inf and -inf cells on the floodplain the flood crosses (and next to the reservoir): a
// NaN block, a +inf block, a -inf strip, scattered single cells of each, one in the DEM corner.
enum class Bad { kNone, kNaN, kPosInf, kNegInf };
Bad bad_cell(int c, int r) {
  const double x = (c + 0.5) * 5.0, y = 200.0 - (r + 0.5) * 5.0;
  if (x > 250.0 && x < 270.0 && y > 80.0 && y < 100.0) return Bad::kNaN;
  if (x > 300.0 && x < 315.0 && y > 105.0 && y < 120.0) return Bad::kPosInf;
  if (x > 200.0 && x < 205.0 && y > 120.0 && y < 150.0) return Bad::kNegInf;
  if (c == 45 && r == 25) return Bad::kNaN;
  if (c == 50 && r == 15) return Bad::kPosInf;
  if (c == 55 && r == 20) return Bad::kNegInf;
  if (c == 12 && r == 12) return Bad::kPosInf;  // beside the reservoir
  if (c == kWidth - 1 && r == kHeight - 1) return Bad::kNegInf;
  return Bad::kNone;
}

TEST(StressCli, DemWithNanAndInfinityCellsRunsAsNodata) {
  const fs::path dir = fresh_dir("stress_nan_dem"), out = dir / "out";
  std::size_t bad = 0;
  write_raster(dir / "dem.tif", valley_with_nodata(), [&](int c, int r) {
    switch (bad_cell(c, r)) {
      case Bad::kNaN: return ++bad, std::numeric_limits<double>::quiet_NaN();
      case Bad::kPosInf: return ++bad, std::numeric_limits<double>::infinity();
      case Bad::kNegInf: return ++bad, -std::numeric_limits<double>::infinity();
      default: return valley_elevation(c, r);
    }
  });
  ASSERT_GT(bad, 20u);
  const Result r = run(base(dir / "dem.tif", "40", "20") + " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = summary(out);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_LT(std::abs(j["water_mass_kg"]["relative_residual"].get<double>()), 1e-10);
  EXPECT_LT(std::abs(j["pollutant_mass_kg"]["relative_residual"].get<double>()), 1e-10);
  EXPECT_GE(j["concentration_kg_m3"]["min"].get<double>(), 0.0);
  EXPECT_LE(j["concentration_kg_m3"]["max"].get<double>(), 2.0);
  std::size_t rasters = 0;
  ASSERT_NO_FATAL_FAILURE(expect_finite_rasters(out, rasters));
  EXPECT_GE(rasters, 9u);
  // The NaN/inf cells are nodata in every map: never wet, never a depth or a level.
  std::size_t wet_downstream = 0;
  for (const char* name : {"max_depth.tif", "max_level.tif", "depth_t000020.tif", "depth_t000040.tif",
                           "max_concentration.tif", "arrival_time.tif"}) {
    const Raster m = read(out / name);
    ASSERT_EQ(m.values.size(), static_cast<std::size_t>(kWidth * kHeight)) << name;
    for (int row = 0; row < kHeight; ++row)
      for (int col = 0; col < kWidth; ++col)
        if (bad_cell(col, row) != Bad::kNone) {
          EXPECT_EQ(m.values[row * kWidth + col], -9999.0f) << name << " col " << col << " row " << row;
        }
  }
  const Raster d = read(out / "max_depth.tif");
  for (int row = 0; row < kHeight; ++row)
    for (int col = 32; col < kWidth; ++col) wet_downstream += d.values[row * kWidth + col] != -9999.0f;
  std::printf("NaN/inf DEM: %zu bad cells, exit %d, %zu rasters all finite, %zu wet cells downstream of the dam, "
              "water residual %.1e, pollutant residual %.1e, C [%g, %g], dt [%g, %g] s, %d steps\n",
              bad, r.code, rasters, wet_downstream, j["water_mass_kg"]["relative_residual"].get<double>(),
              j["pollutant_mass_kg"]["relative_residual"].get<double>(), j["concentration_kg_m3"]["min"].get<double>(),
              j["concentration_kg_m3"]["max"].get<double>(), j["time_step_s"]["min"].get<double>(),
              j["time_step_s"]["max"].get<double>(), j["steps"].get<int>());
  EXPECT_GT(wet_downstream, 20u);  // the flood crossed the bad cells' floodplain
}

TEST(StressCli, CflFiveStopsWithADiagnosis) {
  const fs::path dir = fresh_dir("stress_cfl5"), out = dir / "out";
  write_raster(dir / "dem.tif", valley_with_nodata(), valley_elevation);
  const Result r = run(base(dir / "dem.tif", "40", "2") + " --set time.cfl=5 --out " + out.string());
  std::printf("CFL 5: exit %d, output:\n%s", r.code, r.output.c_str());
  ASSERT_NE(r.code, 124) << "timed out (hung)";
  EXPECT_EQ(r.code, 3) << r.output;
  // The diagnosis names the time, the particle and its position.
  EXPECT_NE(r.output.find("t = "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("particle "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(") m"), std::string::npos) << r.output;
  ASSERT_TRUE(fs::exists(out / "summary.json"));
  const auto j = summary(out);
  EXPECT_EQ(j["status"], "failed");
  ASSERT_TRUE(j.contains("reason"));
  const std::string reason = j["reason"].get<std::string>();
  EXPECT_NE(reason.find("particle "), std::string::npos) << reason;
  EXPECT_NE(reason.find("t = "), std::string::npos) << reason;
  EXPECT_NE(reason.find("term: "), std::string::npos) << reason;  // which term broke
  // The state before the failing step, for a look in ParaView.
  EXPECT_NE(reason.find("last good state"), std::string::npos) << reason;
  EXPECT_TRUE(fs::exists(out / "last_good_particles.h5"));
  EXPECT_TRUE(fs::exists(out / "last_good_particles.xdmf"));
  // The envelopes up to the last good step and the project are kept for a look in QGIS.
  EXPECT_TRUE(fs::exists(out / "max_depth.tif"));
  EXPECT_TRUE(fs::exists(out / "forecast.qgz"));
  std::size_t rasters = 0;
  ASSERT_NO_FATAL_FAILURE(expect_finite_rasters(out, rasters));
  EXPECT_GE(rasters, 3u);  // at least the t = 0 maps
  std::printf("CFL 5: summary reason: %s; %zu rasters written, all finite; simulated %g s in %d steps\n",
              reason.c_str(), rasters, j.value("simulated_time_s", -1.0), j.value("steps", -1));
}

}  // namespace
