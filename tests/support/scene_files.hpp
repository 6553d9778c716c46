// Scene files written for a test into a folder of its own (no GDAL here: the scene tests link
// sphflood_core only; support/valley_scene.hpp writes a scene together with its DEM).
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace sphflood::testing {

// Writes `body` to <tmp>/<folder>/<name> and returns the path (one folder per test file: ctest
// runs the test files side by side).
inline std::filesystem::path write_scene_file(const std::string& folder, const std::string& name,
                                              const std::string& body) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / folder;
  std::filesystem::create_directories(dir);
  const std::filesystem::path p = dir / name;
  std::ofstream(p) << body;
  return p;
}

}  // namespace sphflood::testing
