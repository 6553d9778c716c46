// The `sphflood` executable (SPHFLOOD_EXE, defined by the test target) run as a user runs it:
// its exit code and output, or stdout and stderr apart, and the run record it wrote.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#ifndef SPHFLOOD_EXE
#error "support/cli_runner.hpp needs SPHFLOOD_EXE, the path of the sphflood executable"
#endif

namespace sphflood::testing {

// "<suite>_<test>" of the running test: the name of its scratch files, since ctest runs tests
// side by side.
inline std::string current_test_file_stem() {
  ::testing::UnitTest* u = ::testing::UnitTest::GetInstance();
  return std::string(u->current_test_suite()->name()) + "_" + u->current_test_info()->name();
}

struct CliResult {
  int code = -1;
  std::string output;  // stdout and stderr together
};

// Runs SPHFLOOD_EXE with `args`, its output into `log` (default: a file named after the current
// test), under `timeout` when timeout_s > 0 so that a hang fails the test (exit 124) instead of
// the suite.
inline CliResult run_cli(const std::string& args, int timeout_s = 0, std::filesystem::path log = {}) {
  if (log.empty())
    log = std::filesystem::temp_directory_path() / ("sphflood_cli_" + current_test_file_stem() + ".txt");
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

struct CliStreams {
  int code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

// Runs `<env> SPHFLOOD_EXE <args>` (env: variable assignments such as "OMP_WAIT_POLICY=PASSIVE",
// or ""), stdout read through a pipe and stderr through a file named after the current test.
inline CliStreams run_cli_streams(const std::string& args, const std::string& env = "") {
  const std::filesystem::path err =
      std::filesystem::temp_directory_path() / ("sphflood_cli_stderr_" + current_test_file_stem() + ".txt");
  const std::string cmd =
      (env.empty() ? "" : env + " ") + std::string(SPHFLOOD_EXE) + " " + args + " 2>" + err.string();
  CliStreams r;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::array<char, 4096> buffer{};
  while (pipe && fgets(buffer.data(), buffer.size(), pipe)) r.out += buffer.data();
  const int status = pipe ? pclose(pipe) : -1;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  std::stringstream s;
  s << in.rdbuf();
  r.err = s.str();
  return r;
}

// The run record `summary.json` of an output folder.
inline nlohmann::json read_summary(const std::filesystem::path& out) {
  std::ifstream in(out / "summary.json");
  return nlohmann::json::parse(in);
}

}  // namespace sphflood::testing
