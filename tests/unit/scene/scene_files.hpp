// Helpers for the scene tests: scene files written into a folder of their own, and the message of
// the InputError a call throws.
#pragma once

#include <filesystem>
#include <fstream>
#include <functional>
#include <string>

#include "sphflood/core/error.hpp"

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

// The message of the InputError `f` throws; "" when it throws none.
inline std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace sphflood::testing
