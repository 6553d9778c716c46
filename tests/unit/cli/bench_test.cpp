// `sphflood bench` as a command: its JSON record is complete and consistent, bad input exits 2.
// No timing is asserted (speed is reported by scripts/run_bench.sh, not tested).
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "support/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;

struct BenchRun {
  int code = -1;
  std::string out;  // stdout
  std::string err;  // stderr
};

BenchRun bench(const std::string& args) {
  const sphflood::testing::CliStreams s = sphflood::testing::run_cli_streams("bench " + args, "OMP_WAIT_POLICY=PASSIVE");
  return {s.code, s.out, s.err};
}

// The fields every record has, and the checks that hold whatever the machine's speed.
void expect_consistent(const nlohmann::json& j, long steps) {
  for (const char* key : {"particles", "steps", "threads", "wall_s", "particle_steps_per_s", "share_neighbours",
                          "share_density", "share_forces", "share_transport", "share_bookkeeping", "peak_rss_bytes",
                          "bytes_per_particle"})
    ASSERT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["steps"].get<long>(), steps);
  EXPECT_GT(j["wall_s"].get<double>(), 0.0);
  // particle-steps per second is the particle count times the steps over the wall time; the
  // count can only fall during the run (removals), so the rate is at most particles x steps / wall.
  EXPECT_GT(j["particle_steps_per_s"].get<double>(), 0.0);
  double sum = 0.0;
  for (const char* key : {"share_neighbours", "share_density", "share_forces", "share_transport", "share_bookkeeping"}) {
    const double s = j[key].get<double>();
    EXPECT_GE(s, 0.0) << key;
    EXPECT_LE(s, 1.0) << key;
    sum += s;
  }
  // The phase timers cover the whole step, so the shares add up to the loop's wall time; the
  // rest is the loop itself (measured: 1 - sum below 0.001 at 2000 particles).
  EXPECT_NEAR(sum, 1.0, 0.05);
  EXPECT_GT(j["peak_rss_bytes"].get<double>(), 0.0);
  EXPECT_GT(j["bytes_per_particle"].get<double>(), 0.0);
}

TEST(BenchCommand, DamBreakJsonIsCompleteAndConsistent) {
  const BenchRun r = bench("--particles 2000 --steps 5 --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  expect_consistent(j, 5);
  // A square reservoir of round(sqrt(2000))^2 = 2025 particles, none lost in 10 steps.
  EXPECT_NEAR(j["particles"].get<double>(), 2000.0, 200.0);
  EXPECT_EQ(j["threads"].get<int>(), 1);
  EXPECT_EQ(j["transport"].get<std::string>(), "none");
  // Hydrodynamics only: the transport phase does nothing (only its timer runs).
  EXPECT_LT(j["share_transport"].get<double>(), 0.01);
}

TEST(BenchCommand, ElderTransportIsTimedAsTransport) {
  const BenchRun r = bench("--particles 2000 --steps 5 --transport elder --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  expect_consistent(j, 5);
  EXPECT_EQ(j["transport"].get<std::string>(), "elder");
  // The tensor diffusion does real work: measured share 0.3-0.5 at 2000 particles.
  EXPECT_GT(j["share_transport"].get<double>(), 0.02);
  // The step of C leaves uniform water on both sides, where the limiter skips particles
  // (measured 0.51 of the particle sub-steps here); a ramp leaves none uniform.
  EXPECT_EQ(j["concentration"].get<std::string>(), "step");
  EXPECT_GT(j["limiter_quiet_share"].get<double>(), 0.2);
  EXPECT_LT(j["limiter_quiet_share"].get<double>(), 0.9);
  const BenchRun ramp = bench("--particles 2000 --steps 5 --transport elder --concentration ramp --json");
  ASSERT_EQ(ramp.code, 0) << ramp.err;
  const auto jr = nlohmann::json::parse(ramp.out);
  EXPECT_EQ(jr["concentration"].get<std::string>(), "ramp");
  EXPECT_EQ(jr["limiter_quiet_share"].get<double>(), 0.0);
  EXPECT_GT(jr["share_transport"].get<double>(), 0.02);
}

TEST(BenchCommand, SceneIsBuiltAsTheRunBuildsIt) {
  const fs::path scene = fs::path(SPHFLOOD_SOURCE_DIR) / "data_samples" / "reservoir" / "scene.toml";
  const BenchRun r = bench("--scene " + scene.string() + " --steps 3 --warmup 1 --json --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  expect_consistent(j, 3);
  // The level fill of the sample seeds 1279 particles at 10 m (as `sphflood run` reports).
  EXPECT_NEAR(j["particles"].get<double>(), 1279.0, 20.0);
}

// The real-valley sample is both the forecast scene (about 6 000 particles at 17 m, issue 22's
// valley size) and, at 5.5 m, the end-to-end bench scene of scripts/run_bench.sh (at least
// 50 000 particles): the level fill seeds 5700 and 54 841 (as `sphflood run` reports).
TEST(BenchCommand, ValleySampleHasTheForecastAndBenchSizes) {
  const fs::path scene = fs::path(SPHFLOOD_SOURCE_DIR) / "data_samples" / "lefthand_valley" / "scene.toml";
  const BenchRun forecast = bench("--scene " + scene.string() + " --steps 1 --warmup 0 --json --quiet");
  ASSERT_EQ(forecast.code, 0) << forecast.err;
  EXPECT_NEAR(nlohmann::json::parse(forecast.out)["particles"].get<double>(), 6000.0, 500.0);
  const BenchRun fine = bench("--scene " + scene.string() + " --set fluid.spacing_m=5.5 --steps 1 --warmup 0 --json --quiet");
  ASSERT_EQ(fine.code, 0) << fine.err;
  EXPECT_GE(nlohmann::json::parse(fine.out)["particles"].get<double>(), 50000.0);
}

TEST(BenchCommand, WholeRunIsReportedBesideTheSolverAlone) {
  const fs::path scene = fs::path(SPHFLOOD_SOURCE_DIR) / "data_samples" / "reservoir" / "scene.toml";
  const BenchRun r = bench("--scene " + scene.string() +
                           " --set run.duration_s=4 --set run.output_every_s=2 --whole-run --json --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j.contains("whole_run"));
  const auto& w = j["whole_run"];
  // The solver alone walks the whole run's trajectory: observers and outputs do not touch the
  // particles, so it takes exactly the same steps to the same end.
  expect_consistent(j, w["steps"].get<long>());
  EXPECT_DOUBLE_EQ(w["simulated_s"].get<double>(), 4.0);
  EXPECT_GT(w["steps"].get<long>(), 3);
  EXPECT_GT(w["particle_steps_per_s"].get<double>(), 0.0);
  double sum = 0.0;
  for (const char* key : {"share_setup", "share_solver", "share_observers", "share_outputs", "share_checkpoint", "share_other"})
    sum += w[key].get<double>();
  EXPECT_NEAR(sum, 1.0, 1e-3);
  EXPECT_GT(w["share_observers"].get<double>(), 0.0);
  EXPECT_GT(w["share_outputs"].get<double>(), 0.0);
  EXPECT_NEAR(w["ratio_to_solver_only"].get<double>(),
              w["particle_steps_per_s"].get<double>() / j["particle_steps_per_s"].get<double>(), 1e-9);
}

TEST(BenchCommand, BadInputExitsTwoAndSaysWhich) {
  BenchRun r = bench("--particles 2000 --transport sideways");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--transport"), std::string::npos) << r.err;
  r = bench("--particles 2000 --concentration wavy");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--concentration"), std::string::npos) << r.err;
  r = bench("--particles 2000 --steps 0");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--steps"), std::string::npos) << r.err;
  r = bench("--scene /nonexistent/scene.toml");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("/nonexistent/scene.toml"), std::string::npos) << r.err;
  r = bench("--scene x.toml --whole-run --steps 3");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("--steps"), std::string::npos) << r.err;
  r = bench("--particles 2000 --whole-run");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--whole-run"), std::string::npos) << r.err;
  r = bench("--scene x.toml --particles 1000");
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
