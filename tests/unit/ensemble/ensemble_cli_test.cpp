// `sphflood ensemble` end to end on a small valley: members through the forecast, the maps on the
// DEM's grid, members.csv reproducible from the seed, a failing member recorded and excluded,
// --resume running only the missing members and giving the same maps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "support/cli_runner.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"
#include "support/valley_scene.hpp"

namespace {

namespace fs = std::filesystem;
using sphflood::testing::CliResult;
using sphflood::testing::read_raster;
using sphflood::testing::run_cli;

const std::string kEnsemble =
    "[ensemble]\nmembers = 4\nseed = 11\nvary = \"roughness=lognormal(0.03,0.3); transport.alpha_trans=uniform(0.3,0.9)\"\n"
    "source_disc = \"500110,4400100,10\"\ndepth_thresholds_m = \"0.05,0.3\"\nconcentration_thresholds = \"0.02\"\n";

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// members.csv less its last column (the members' wall times differ between runs).
std::string without_wall_times(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

nlohmann::json read_json(const fs::path& p) { return nlohmann::json::parse(read_text(p)); }

TEST(EnsembleCli, MembersMapsAndResume) {
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_cli"), out = dir / "ens";
  const fs::path scene = sphflood::testing::write_ensemble_scene(dir, kEnsemble);
  const CliResult r = run_cli("ensemble --scene " + scene.string() + " --out " + out.string() + " --threads 1", 300);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = read_json(out / "ensemble_summary.json");
  EXPECT_EQ(summary["status"], "completed");
  EXPECT_EQ(summary["members_done"], 4);
  EXPECT_TRUE(summary["members_failed"].empty());
  ASSERT_EQ(summary["probability_maps"].size(), 3u);
  for (const auto& m : summary["probability_maps"]) {
    const double p = m["max_probability"];
    EXPECT_NEAR(m["standard_error"].get<double>(), std::sqrt(p * (1 - p) / 4), 1e-12);
  }
  // The maps on the members' grid and CRS; probabilities are multiples of 1/4.
  const auto member = read_raster(out / "members" / "m000000" / "max_depth.tif");
  for (const char* name : {"p_depth_gt_0.05.tif", "p_depth_gt_0.3.tif", "p_concentration_gt_0.02.tif",
                           "mean_max_concentration.tif", "max_concentration_p50.tif", "arrival_time_p90.tif",
                           "flood_arrival_time_p50.tif"}) {
    const auto map = read_raster(out / name);
    ASSERT_EQ(map.values.size(), member.values.size()) << name;
    EXPECT_EQ(map.gt, member.gt) << name;
    EXPECT_EQ(map.epsg, member.epsg) << name;
    EXPECT_TRUE(fs::exists(out / (fs::path(name).stem().string() + ".qml"))) << name;
  }
  const auto p05 = read_raster(out / "p_depth_gt_0.05.tif");
  int wet = 0;
  for (float v : p05.values) {
    if (v == -9999.0f) continue;
    ++wet;
    EXPECT_EQ(v * 4, std::round(v * 4));
  }
  EXPECT_GT(wet, 50);
  // Snapshots off in the members: envelopes only.
  EXPECT_FALSE(fs::exists(out / "members" / "m000000" / "depth_t000005.tif"));
  EXPECT_FALSE(fs::exists(out / "members" / "m000000" / "forecast.nc"));
  EXPECT_TRUE(fs::exists(out / "gauges_quantiles.csv"));
  EXPECT_NE(read_text(out / "gauges_quantiles.csv").find("dam,10,4,"), std::string::npos);

  // members.csv: one row per member with the drawn values, the same for the same seed.
  const std::string csv = read_text(out / "members.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "member,roughness,transport.alpha_trans,source_x,source_y,status,exit_code,"
                                          "wall_time_s");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);

  // --resume after losing two members reruns those two only and gives the same maps.
  const auto before = read_raster(out / "p_concentration_gt_0.02.tif").values;
  const auto mean_before = read_raster(out / "mean_max_concentration.tif").values;
  for (const char* m : {"m000001", "m000003"}) {
    fs::remove_all(out / "members" / m);
    fs::remove(out / "members" / (std::string(m) + ".json"));
  }
  const CliResult again = run_cli("ensemble --resume " + out.string(), 300);
  ASSERT_EQ(again.code, 0) << again.output;
  EXPECT_NE(again.output.find("2 to run"), std::string::npos) << again.output;
  EXPECT_EQ(read_raster(out / "p_concentration_gt_0.02.tif").values, before);
  EXPECT_EQ(read_raster(out / "mean_max_concentration.tif").values, mean_before);
  EXPECT_EQ(without_wall_times(read_text(out / "members.csv")), without_wall_times(csv));

  // A second ensemble into the same folder is refused (exit 2) without --overwrite.
  const CliResult refused = run_cli("ensemble --scene " + scene.string() + " --out " + out.string(), 60);
  EXPECT_EQ(refused.code, 2) << refused.output;
  EXPECT_NE(refused.output.find("already holds an ensemble"), std::string::npos) << refused.output;
}

TEST(EnsembleCli, FailedMembersAreRecordedAndExcluded) {
  // CFL 5 blows the valley up (tests/stress: exit 3); a choice of 0.2 or 5 under the Latin
  // hypercube gives exactly two of four members each.
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_cli_fail"), out = dir / "ens";
  const fs::path scene = sphflood::testing::write_ensemble_scene(dir, "[ensemble]\nmembers = 4\nvary = \"time.cfl=choice(0.2,5)\"\n");
  // 30 s: CFL 5 breaks down at t = 25 s.
  const CliResult r = run_cli("ensemble --scene " + scene.string() + " --out " + out.string() +
                                  " --threads 1 --set run.duration_s=30",
                              300);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto summary = read_json(out / "ensemble_summary.json");
  EXPECT_EQ(summary["members_done"], 2);
  ASSERT_EQ(summary["members_failed"].size(), 2u);
  for (const auto& f : summary["members_failed"]) {
    EXPECT_EQ(f["exit_code"], 3);
    EXPECT_FALSE(f["reason"].get<std::string>().empty());
  }
  const std::string csv = read_text(out / "members.csv");
  EXPECT_NE(csv.find(",5,failed,3,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",0.20000000000000001,completed,0,"), std::string::npos) << csv;
  // Probabilities over the two completed members: multiples of 1/2.
  for (float v : read_raster(out / "p_depth_gt_0.1.tif").values)
    if (v != -9999.0f) {
      EXPECT_EQ(v * 2, std::round(v * 2));
    }
}

TEST(EnsembleCli, IdenticalMembersGiveTheirOwnMaps) {
  // Three members drawing the one value of a choice are the same forecast: every probability is
  // 0 or 1 as that forecast's envelope exceeds the threshold, and the mean and quantiles of max C
  // are its max C (3 x / 3 is exact in double for a float x).
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_cli_same"), out = dir / "ens";
  const fs::path scene = sphflood::testing::write_ensemble_scene(
      dir, "[ensemble]\nmembers = 3\nvary = \"roughness=choice(0.03)\"\ndepth_thresholds_m = \"0.5\"\n"
           "concentration_thresholds = \"0.1\"\n");
  const CliResult r = run_cli("ensemble --scene " + scene.string() + " --out " + out.string() + " --threads 1", 300);
  ASSERT_EQ(r.code, 0) << r.output;
  const fs::path m0 = out / "members" / "m000000";
  const auto depth = read_raster(m0 / "max_depth.tif").values, conc = read_raster(m0 / "max_concentration.tif").values;
  const auto arrival = read_raster(m0 / "arrival_time.tif").values;
  const auto pd = read_raster(out / "p_depth_gt_0.5.tif").values, pc = read_raster(out / "p_concentration_gt_0.1.tif").values;
  const auto mean = read_raster(out / "mean_max_concentration.tif").values;
  const auto c10 = read_raster(out / "max_concentration_p10.tif").values;
  const auto a90 = read_raster(out / "arrival_time_p90.tif").values;
  ASSERT_EQ(pd.size(), depth.size());
  int deep = 0, polluted = 0;
  for (std::size_t k = 0; k < depth.size(); ++k) {
    if (depth[k] == -9999.0f) {
      EXPECT_EQ(pd[k], -9999.0f) << k;
      continue;
    }
    const float c = conc[k] == -9999.0f ? 0.0f : conc[k];
    EXPECT_EQ(pd[k], depth[k] > 0.5f ? 1.0f : 0.0f) << k;
    EXPECT_EQ(pc[k], c > 0.1f ? 1.0f : 0.0f) << k;
    EXPECT_EQ(mean[k], c) << k;
    EXPECT_EQ(c10[k], c) << k;
    EXPECT_EQ(a90[k], arrival[k]) << k;
    deep += pd[k] == 1.0f;
    polluted += pc[k] == 1.0f;
  }
  EXPECT_GT(deep, 10);
  EXPECT_GT(polluted, 10);
}

TEST(EnsembleCli, InterruptedEnsembleResumesToTheUninterruptedMaps) {
  // Ctrl-C (SIGINT) 1.5 s into an ensemble of 60 short members (0.07-0.3 s each): exit 130, the
  // summary says interrupted with members missing, and --resume completes it with the maps of an
  // ensemble that was never interrupted.
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_cli_interrupt");
  const fs::path scene = sphflood::testing::write_ensemble_scene(
      dir, "[ensemble]\nmembers = 60\nvary = \"roughness=uniform(0.02,0.05)\"\n");
  const std::string args = " ensemble --scene " + scene.string() + " --threads 1 --quiet --out ";
  const fs::path code_file = dir / "code.txt";
  const std::string cmd = "bash -c '" + std::string(SPHFLOOD_EXE) + args + (dir / "cut").string() +
                          " & pid=$!; sleep 1.5; kill -INT $pid; wait $pid; echo $? > " + code_file.string() + "'";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(read_text(code_file), "130\n");
  const auto cut = read_json(dir / "cut" / "ensemble_summary.json");
  EXPECT_EQ(cut["status"], "interrupted");
  EXPECT_GT(cut["members_missing"].get<int>(), 0);
  EXPECT_FALSE(fs::exists(dir / "cut" / "p_depth_gt_0.1.tif"));
  const CliResult resumed = run_cli("ensemble --resume " + (dir / "cut").string(), 300);
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(read_json(dir / "cut" / "ensemble_summary.json")["members_done"], 60);
  const CliResult whole = run_cli(args + (dir / "whole").string(), 300);
  ASSERT_EQ(whole.code, 0) << whole.output;
  for (const char* name : {"p_depth_gt_0.1.tif", "p_concentration_gt_0.01.tif", "mean_max_concentration.tif",
                           "arrival_time_p50.tif"})
    EXPECT_EQ(read_raster(dir / "cut" / name).values, read_raster(dir / "whole" / name).values) << name;
  std::printf("interrupted with %d of 60 members missing; resumed to the uninterrupted maps\n",
              cut["members_missing"].get<int>());
}

TEST(EnsembleCli, BadPlanIsRefusedBeforeAnythingRuns) {
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_cli_bad"), out = dir / "ens";
  const fs::path scene = sphflood::testing::write_ensemble_scene(dir, "[ensemble]\nmembers = 50\nvary = \"roughness=normal(0.03,0.02)\"\n");
  const CliResult r = run_cli("ensemble --scene " + scene.string() + " --out " + out.string(), 60);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("drew roughness = "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("narrow its distribution"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
