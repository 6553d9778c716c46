// The sphflood subcommands; main() only parses arguments and maps errors to exit codes.
#pragma once

#include <string>
#include <vector>

namespace sphflood::cli {

struct InfoOptions {
  std::string dem;
  std::string roughness;  // number or raster path; empty: scene value
  std::string scene;      // TOML scene file; empty: none
  std::vector<std::string> assignments;  // --set key=value
  std::vector<std::string> sources;      // --source X,Y,R[,C0]: report its default initial water
  std::string spill_volume, spill_rate;  // --spill-volume V, --spill-rate Q,T: the source's own liquid
  std::string out;        // when set: write bed rasters, info.json and the resolved scene here
  double bed_spacing = -1.0;  // < 0: scene value
  bool json = false;      // print the summary as JSON instead of text
};

struct RunOptions {
  std::string dem, scene, out, roughness, initial_depth, gauges_file, resume;
  std::vector<std::string> sources, gauges, receptors, assignments;
  std::vector<std::string> inflows, outflows;  // --inflow / --outflow
  std::string water_level, water_seed, dam, spacing, duration, output_every, diffusion;
  std::string arrival_threshold, depth_threshold, threads;
  std::string spill_volume, spill_rate;  // --spill-volume V, --spill-rate Q,T: the --source's own liquid
  bool overwrite = false;
  bool quiet = false;
};

struct BenchOptions {
  long particles = 100000;
  long steps = 50;
  long warmup = 5;
  int threads = 1;
  std::string transport = "none";  // none | isotropic | elder (synthetic dam break only)
  double diffusivity = 0.1;        // m^2/s, --transport isotropic
  std::string concentration = "step";  // step | ramp: the dam break's pollutant
  std::string scene;               // non-empty: time this scene instead of the dam break
  std::vector<std::string> assignments;  // --set key=value on the scene
  bool whole_run = false;          // --scene also run whole, as `sphflood run` does
  bool json = false;
};

// `sphflood bench`: particle-steps per second, phase shares and memory of the time loop.
int run_bench(const BenchOptions& options);

struct VerifyOptions {
  bool quick = false, full = false;  // the level: coarsest two spacings, or every spacing
  std::vector<std::string> cases;    // --case NAME (repeatable); empty: every case
  std::vector<std::string> assignments;  // --set key=value: applied to the scene-based cases
  std::string out;                   // default ./sphflood_verify
  std::string plot_script;           // default $SPHFLOOD_PLOT_SCRIPT or the source tree's scripts/
  bool no_plot = false;
};

// Exit code of `sphflood verify` when a case misses one of its targets.
inline constexpr int kVerifyFailed = 4;

// `sphflood verify`: the validation cases against exact solutions. Returns 0 or kVerifyFailed.
int run_verify(const VerifyOptions& options);

// `sphflood run` (the default): the forecast. Returns the exit code.
int run_run(const RunOptions& options);

struct EnsembleOptions {
  std::string scene, out, resume, threads;
  std::vector<std::string> assignments;  // --set key=value
  long long members = -1, seed = -1;     // < 0: the scene's ensemble.members / ensemble.seed
  bool overwrite = false;
  bool quiet = false;
};

// `sphflood ensemble`: members drawn from the scene's [ensemble] keys, each a forecast, reduced
// to probability and quantile maps. Returns the exit code.
int run_ensemble(const EnsembleOptions& options);

// `sphflood info`: describes a DEM (and roughness) as the solver will see it. Returns 0.
int run_info(const InfoOptions& options);

// `sphflood schema`: the scene keys as a Markdown table.
int run_schema();

}  // namespace sphflood::cli
