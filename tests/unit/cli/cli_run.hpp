// Helpers for end-to-end tests of the `sphflood` executable: run it, read the rasters and the
// run record it wrote (shared by the CLI, refinement and stress tests).
#pragma once

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <sys/wait.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace sphflood::testing {

struct CliResult {
  int code = -1;
  std::string output;  // stdout and stderr together
};

// Runs SPHFLOOD_EXE with `args`, its output into `log` (default: a file named after the current
// test, since ctest runs tests side by side), under `timeout` when timeout_s > 0 so that a hang
// fails the test (exit 124) instead of the suite.
inline CliResult run_cli(const std::string& args, int timeout_s = 0, std::filesystem::path log = {}) {
  if (log.empty())
    log = std::filesystem::temp_directory_path() /
          (std::string("sphflood_cli_") + ::testing::UnitTest::GetInstance()->current_test_suite()->name() + "_" +
           ::testing::UnitTest::GetInstance()->current_test_info()->name() + ".txt");
  const std::string prefix = timeout_s > 0 ? "timeout " + std::to_string(timeout_s) + " " : "";
  const std::string cmd = prefix + std::string(SPHFLOOD_EXE) + " " + args + " >" + log.string() + " 2>&1";
  const int status = std::system(cmd.c_str());
  CliResult r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(log);
  std::string line;
  while (std::getline(in, line)) r.output += line + "\n";
  return r;
}

// A single-band raster as written: size, geotransform, EPSG code, nodata and values (empty when
// the file cannot be read).
struct RasterData {
  int width = 0, height = 0;
  std::array<double, 6> gt{};
  std::string epsg;
  double nodata = 0.0;
  std::vector<float> values;
};

inline RasterData read_raster(const std::filesystem::path& path) {
  GDALAllRegister();
  RasterData r;
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  if (!ds) return r;
  r.width = ds->GetRasterXSize();
  r.height = ds->GetRasterYSize();
  ds->GetGeoTransform(r.gt.data());
  if (const OGRSpatialReference* srs = ds->GetSpatialRef())
    if (const char* code = srs->GetAuthorityCode(nullptr)) r.epsg = code;
  GDALRasterBand* band = ds->GetRasterBand(1);
  r.nodata = band->GetNoDataValue();
  r.values.resize(static_cast<std::size_t>(r.width) * r.height);
  if (band->RasterIO(GF_Read, 0, 0, r.width, r.height, r.values.data(), r.width, r.height, GDT_Float32, 0, 0) !=
      CE_None)
    r.values.clear();
  GDALClose(ds);
  return r;
}

// The run record `summary.json` of an output folder.
inline nlohmann::json read_summary(const std::filesystem::path& out) {
  std::ifstream in(out / "summary.json");
  return nlohmann::json::parse(in);
}

}  // namespace sphflood::testing
