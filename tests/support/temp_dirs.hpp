// Scratch folders for tests: a fresh (emptied) folder under TMPDIR, which tests/CMakeLists.txt
// points into the build tree, optionally named after the running test.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace sphflood::testing {

// <tmp>/sphflood_test_<name>, emptied and created.
inline std::filesystem::path fresh_dir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("sphflood_test_" + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The running test's name (without its suite).
inline std::string current_test_name() { return ::testing::UnitTest::GetInstance()->current_test_info()->name(); }

// fresh_dir(<prefix><test name>): one folder per test, since ctest runs the tests of a file side by side.
inline std::filesystem::path fresh_test_dir(const std::string& prefix) { return fresh_dir(prefix + current_test_name()); }

}  // namespace sphflood::testing
