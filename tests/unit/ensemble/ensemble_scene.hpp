// The small valley scene the ensemble tests run (serial and under mpirun).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

#include "../io/test_rasters.hpp"

namespace sphflood::testing {

// The valley of tests/unit/cli/run_test.cpp: 5 m cells falling to the east with parabolic sides,
// a reservoir filled to 100.5 m behind a dam at x = 500150 m, a source in it; 10 s only.
inline std::filesystem::path write_ensemble_scene(const std::filesystem::path& dir, const std::string& ensemble) {
  RasterSpec spec;
  spec.width = 80;
  spec.height = 40;
  spec.gt = {500000.0, 5.0, 0.0, 4400200.0, 0.0, -5.0};
  write_raster(dir / "dem.tif", spec, [](int c, int r) {
    const double x = (c + 0.5) * 5.0, y = 200.0 - (r + 0.5) * 5.0;
    return 100.0 - 0.01 * x + 0.002 * (y - 100.0) * (y - 100.0);
  });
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
