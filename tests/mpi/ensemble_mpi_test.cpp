// `mpirun -np 2 sphflood ensemble` against the serial run of the same members (label `mpi`):
// the maps are identical bit for bit, and every member ran exactly once on one of the ranks.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "support/cli_runner.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"
#include "support/valley_scene.hpp"

namespace {

namespace fs = std::filesystem;
using sphflood::testing::run_cli;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(EnsembleMpi, TwoRanksGiveTheSerialMaps) {
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_mpi");
  const fs::path scene = sphflood::testing::write_ensemble_scene(
      dir, "[ensemble]\nmembers = 6\nseed = 5\nvary = \"roughness=uniform(0.02,0.06)\"\n"
           "source_disc = \"500115,4400100,10\"\nconcentration_thresholds = \"0.02,0.2\"\n");
  const auto serial = run_cli("ensemble --scene " + scene.string() + " --out " + (dir / "serial").string() +
                                  " --threads 1",
                              300);
  ASSERT_EQ(serial.code, 0) << serial.output;
  // Open MPI refuses root without these (CI containers run as root).
  const std::string root = geteuid() == 0 ? "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 " : "";
  const std::string cmd = root + "OMP_NUM_THREADS=1 " + SPHFLOOD_MPIEXEC + " -np 2 --oversubscribe " + SPHFLOOD_EXE +
                          " ensemble --scene " + scene.string() + " --out " + (dir / "mpi").string() +
                          " --threads 1 >" + (dir / "mpi.log").string() + " 2>&1";
  const int status = std::system(("timeout 300 bash -c '" + cmd + "'").c_str());
  ASSERT_EQ(WEXITSTATUS(status), 0) << read_text(dir / "mpi.log");
  const std::string log = read_text(dir / "mpi.log");
  EXPECT_NE(log.find("on 2 rank(s)"), std::string::npos) << log;
  const auto summary = nlohmann::json::parse(read_text(dir / "mpi" / "ensemble_summary.json"));
  EXPECT_EQ(summary["ranks"], 2);
  EXPECT_EQ(summary["members_done"], 6);
  for (const char* name : {"p_depth_gt_0.1.tif", "p_concentration_gt_0.02.tif", "p_concentration_gt_0.2.tif",
                           "mean_max_concentration.tif", "max_concentration_p10.tif", "max_concentration_p90.tif",
                           "arrival_time_p50.tif"}) {
    const auto a = sphflood::testing::read_raster(dir / "serial" / name);
    const auto b = sphflood::testing::read_raster(dir / "mpi" / name);
    ASSERT_FALSE(a.values.empty()) << name;
    EXPECT_EQ(a.values, b.values) << name;
    EXPECT_EQ(a.gt, b.gt) << name;
  }
  EXPECT_EQ(read_text(dir / "serial" / "gauges_quantiles.csv"), read_text(dir / "mpi" / "gauges_quantiles.csv"));
}

}  // namespace
