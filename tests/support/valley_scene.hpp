// The valley that the end-to-end runs share: its DEM written with GDAL, its reservoir as flags,
// and the ensemble tests' scene file built on it.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "support/raster_files.hpp"

namespace sphflood::testing {

// The valley: 80 x 40 cells of 5 m, lower-left corner (500000, 4400000) in UTM 13N, falling to
// the east (x) at 1 % with parabolic sides about local y = 100 m; no nodata.
inline RasterSpec valley_spec() {
  RasterSpec spec;
  spec.width = 80;
  spec.height = 40;
  spec.gt = {500000.0, 5.0, 0.0, 4400200.0, 0.0, -5.0};
  return spec;
}

// The valley's elevation of cell (col, row), in m.
inline double valley_elevation(int c, int r) {
  const double x = (c + 0.5) * 5.0, y = 200.0 - (r + 0.5) * 5.0;
  return 100.0 - 0.01 * x + 0.002 * (y - 100.0) * (y - 100.0);
}

// Writes the valley to <dir>/dem.tif and returns the path.
inline std::filesystem::path write_valley_dem(const std::filesystem::path& dir) {
  write_raster(dir / "dem.tif", valley_spec(), valley_elevation);
  return dir / "dem.tif";
}

// The valley's reservoir as flags: filled to 100.5 m from a seed behind a dam across the valley
// at x = 500150 m.
inline const std::string kValleyReservoirFlags =
    " --water-level 100.5 --water-seed 500100,4400100 --dam 500150,4400000,500150,4400200";

// The valley scene the ensemble tests run (serial and under mpirun): the reservoir, a source in
// it, a gauge at the dam, 10 s only, with `ensemble` (TOML tables) appended.
inline std::filesystem::path write_ensemble_scene(const std::filesystem::path& dir, const std::string& ensemble) {
  write_valley_dem(dir);
  std::ofstream(dir / "scene.toml") << "[dem]\nfile = \"dem.tif\"\n"
                                       "[water]\nlevel = 100.5\nseed = \"500100,4400100\"\n"
                                       "dam = \"500150,4400000,500150,4400200\"\n"
                                       "[run]\nduration_s = 10.0\noutput_every_s = 5.0\n"
                                       "[output]\ngauges = \"dam,500140,4400100\"\n"
                                    << ensemble
                                    << "\n[[source]]\nx = 500120.0\ny = 4400100.0\nradius = 20.0\nc0 = 2.0\n";
  return dir / "scene.toml";
}

}  // namespace sphflood::testing
