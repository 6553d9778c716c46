// sphflood command line: argument parsing and exit codes; the work is in the subcommands.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <string>
#include <vector>
#include <exception>
#include <iostream>

#include "sphflood/cli/commands.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/version.hpp"

namespace {

constexpr const char* kExitCodes =
    "Exit codes: 0 success; 2 bad input or usage (nothing computed, nothing written);\n"
    "            3 numerical failure (diagnosis printed); 1 unexpected internal error;\n"
    "            4 `sphflood verify`: a case missed its tolerance.\n"
    "Scene keys and units: docs/scene_format.md (or `sphflood schema`).";

}  // namespace

int main(int argc, char** argv) {
  using namespace sphflood;
  CLI::App app{"sphflood: SPH shallow-water flood and pollutant transport on GeoTIFF terrain"};
  app.footer(kExitCodes);
  app.set_version_flag("--version", std::string("sphflood ") + kVersion);
  app.require_subcommand(1);
  bool quiet = false;
  app.add_flag("--quiet,-q", quiet, "Only print errors")->trigger_on_parse();

  cli::InfoOptions info;
  CLI::App* info_cmd = app.add_subcommand(
      "info", "Describe a DEM as sphflood sees it: size, CRS, extent, elevations, nodata, slope");
  info_cmd->add_option("--dem", info.dem, "DEM raster (GeoTIFF or any single-band GDAL raster)");
  info_cmd->add_option("--roughness", info.roughness, "Manning n: a number or a raster path");
  info_cmd->add_option("--scene", info.scene, "TOML scene file (flags and --set override it)");
  info_cmd->add_option("--set", info.assignments, "Override any scene key: --set key=value");
  info_cmd->add_option("--source", info.sources,
                       "X,Y,R[,C0]: report the initial water a run with this source gets by default "
                       "(the depression around it filled to its pour level, or none)");
  info_cmd->add_option("--spill-volume", info.spill_volume, "V (m3): the --source spills V of its own liquid at t = 0");
  info_cmd->add_option("--spill-rate", info.spill_rate, "Q,T: the --source spills Q m3/s of its own liquid for T s");
  info_cmd->add_option("--bed-spacing", info.bed_spacing,
                       "Average the bed onto a coarser grid of this spacing (m)");
  info_cmd->add_option("--out", info.out,
                       "Also write bed_elevation.tif, bed_slope.tif, info.json and the resolved "
                       "scene into this folder");
  info_cmd->add_flag("--json", info.json, "Print the summary as JSON");
  info_cmd->add_flag("--quiet,-q", quiet, "Only print errors");
  info_cmd->footer(kExitCodes);

  CLI::App* schema_cmd = app.add_subcommand("schema", "Print every scene key as a Markdown table");

  cli::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Forecast a flood and its pollutant (the default subcommand): sphflood --dem DEM "
             "--water-level Z --source X,Y,R");
  run_cmd->add_option("--dem", run.dem, "DEM raster (GeoTIFF or any single-band GDAL raster)");
  run_cmd->add_option("--source", run.sources,
                      "X,Y,R[,C0]: instantaneous pollutant disc in DEM map units, C0 kg/m3 (default 1); repeatable");
  run_cmd->add_option("--spill-volume", run.spill_volume,
                      "V (m3): the --source brings its own liquid, V of water carrying C0 released on the disc at t = 0");
  run_cmd->add_option("--spill-rate", run.spill_rate,
                      "Q,T: the --source brings its own liquid, Q m3/s of water carrying C0 for T s");
  run_cmd->add_option("--water-level", run.water_level,
                      "Z (m): fill the cells connected to the seed whose bed is below Z");
  run_cmd->add_option("--water-seed", run.water_seed, "X,Y: where the fill starts (default: the first source)");
  run_cmd->add_option("--dam", run.dam, "X0,Y0,X1,Y1: a dam the fill does not cross; it breaks at t = 0");
  run_cmd->add_option("--inflow", run.inflows,
                      "X0,Y0,X1,Y1,Q[,C]: an inflow line (map units) with discharge Q (m3/s) and "
                      "concentration C (kg/m3, default 0); repeatable");
  run_cmd->add_option("--outflow", run.outflows,
                      "X0,Y0,X1,Y1[,D]: an outflow line (map units), free or holding depth D (m); repeatable");
  run_cmd->add_option("--initial-depth", run.initial_depth, "Raster of initial depth (m), instead of a level fill");
  run_cmd->add_option("--roughness", run.roughness, "Manning n: a number or a raster (default 0.03)");
  run_cmd->add_option("--spacing", run.spacing, "Fluid particle spacing DX (m; default the DEM resolution)");
  run_cmd->add_option("--duration", run.duration, "Simulated time T (s; default 600)");
  run_cmd->add_option("--output-every", run.output_every, "Output interval (s; default duration / 10)");
  run_cmd->add_option("--diffusion", run.diffusion, "none | constant:D | elder (default elder)");
  run_cmd->add_option("--gauge", run.gauges, "NAME,X,Y: a gauge in DEM map units; repeatable");
  run_cmd->add_option("--gauges", run.gauges_file, "CSV of gauges: name,x,y");
  run_cmd->add_option("--receptor", run.receptors,
                      "NAME,X,Y[,THRESHOLD]: a receptor (intake) in DEM map units, threshold in kg/m^3 "
                      "(default: the arrival threshold); repeatable");
  run_cmd->add_option("--arrival-threshold", run.arrival_threshold,
                      "C (kg/m3) of the arrival time (default 1 % of the largest C0)");
  run_cmd->add_option("--depth-threshold", run.depth_threshold, "Depth (m) of the flood arrival time (default 0.05)");
  run_cmd->add_option("--out", run.out, "Output folder (default ./sphflood_out)");
  run_cmd->add_option("--threads", run.threads, "OpenMP threads (default all cores)");
  run_cmd->add_option("--scene", run.scene, "TOML scene file (flags and --set override it)");
  run_cmd->add_option("--set", run.assignments, "Override any scene key: --set key=value");
  run_cmd->add_option("--resume", run.resume, "Continue the interrupted run in this folder");
  run_cmd->add_flag("--overwrite", run.overwrite, "Replace a run already in the output folder");
  run_cmd->add_flag("--quiet,-q", quiet, "Only print errors");
  run_cmd->footer(kExitCodes);

  cli::EnsembleOptions ensemble;
  CLI::App* ensemble_cmd = app.add_subcommand(
      "ensemble", "Run an ensemble of forecasts drawn from the scene's [ensemble] keys and map the probability "
                  "of exceeding depth and concentration thresholds (mpirun farms members out over ranks)");
  ensemble_cmd->add_option("--scene", ensemble.scene, "Base TOML scene file with its [ensemble] keys");
  ensemble_cmd->add_option("--members", ensemble.members, "Members M (ensemble.members)")->check(CLI::PositiveNumber);
  ensemble_cmd->add_option("--seed", ensemble.seed, "Seed of the draws (ensemble.seed)")->check(CLI::NonNegativeNumber);
  ensemble_cmd->add_option("--out", ensemble.out, "Ensemble folder (default output.dir)");
  ensemble_cmd->add_option("--set", ensemble.assignments, "Override any scene key: --set key=value");
  ensemble_cmd->add_option("--threads", ensemble.threads, "OpenMP threads of each member (default all cores)");
  ensemble_cmd->add_option("--resume", ensemble.resume, "Run the members still missing in this ensemble folder");
  ensemble_cmd->add_flag("--overwrite", ensemble.overwrite, "Replace an ensemble already in the folder");
  ensemble_cmd->add_flag("--quiet,-q", quiet, "Only print errors");
  ensemble_cmd->footer(kExitCodes);

  cli::BenchOptions bench;
  CLI::App* bench_cmd = app.add_subcommand(
      "bench", "Time the solver: a 2-D dam break of N particles (or a scene) for K steps");
  auto* bench_particles = bench_cmd->add_option("--particles", bench.particles, "Fluid particles N of the dam break (default 100000)");
  auto* bench_steps = bench_cmd->add_option("--steps", bench.steps, "Timed steps K (default 50)");
  auto* bench_warmup = bench_cmd->add_option("--warmup", bench.warmup, "Untimed steps before them (default 5)");
  bench_cmd->add_option("--threads", bench.threads, "OpenMP threads (default 1)");
  auto* bench_transport = bench_cmd->add_option("--transport", bench.transport, "none | isotropic | elder (default none)");
  bench_cmd->add_option("--diffusivity", bench.diffusivity, "D (m^2/s) of --transport isotropic (default 0.1)");
  auto* bench_concentration = bench_cmd->add_option(
      "--concentration", bench.concentration,
      "The pollutant: step (C = 1 in the half next to the dam) or ramp (C rising across the reservoir, "
      "uniform nowhere) (default step)");
  bench_cmd->add_option("--scene", bench.scene, "Time this scene (as `sphflood run` builds it) instead")
      ->excludes(bench_particles)
      ->excludes(bench_transport)
      ->excludes(bench_concentration);
  bench_cmd->add_option("--set", bench.assignments, "Override a key of --scene: --set key=value");
  bench_cmd->add_flag("--whole-run", bench.whole_run,
                      "Run the --scene whole as `sphflood run` does (observers and outputs, into a "
                      "temporary folder) and report it beside the solver alone over the same run's steps")
      ->excludes(bench_steps)
      ->excludes(bench_warmup);
  bench_cmd->add_flag("--json", bench.json, "Print one JSON object");
  bench_cmd->add_flag("--quiet,-q", quiet, "Only print errors");
  bench_cmd->footer(kExitCodes);
  cli::VerifyOptions verify;
  CLI::App* verify_cmd = app.add_subcommand(
      "verify", "Run the validation cases at several resolutions against exact solutions; write "
                "verification.json, verification.csv and error_vs_runtime.png");
  auto* quick_flag = verify_cmd->add_flag("--quick", verify.quick, "Only the coarsest two spacings of each case (CI)");
  verify_cmd->add_flag("--full", verify.full, "Every spacing, the finer ones included (~20 min on 2 cores)")
      ->excludes(quick_flag);
  verify_cmd->add_option("--case", verify.cases, "Run only this case (repeatable; an unknown name lists them)");
  verify_cmd->add_option("--set", verify.assignments,
                         "Override a scene key in the scene-based cases (lab-isolated-obstacle), e.g. "
                         "--set swe.pressure=variational (repeatable)");
  verify_cmd->add_option("--out", verify.out, "Output folder (default ./sphflood_verify)");
  verify_cmd->add_option("--plot-script", verify.plot_script,
                         "The matplotlib script (default $SPHFLOOD_PLOT_SCRIPT, else scripts/plot_verification.py)");
  verify_cmd->add_flag("--no-plot", verify.no_plot, "Do not draw error_vs_runtime.png");
  verify_cmd->add_flag("--quiet,-q", quiet, "Only print errors");
  verify_cmd->footer(kExitCodes);

  // `run` is the default subcommand: `sphflood --dem ...` means `sphflood run --dem ...`.
  std::vector<std::string> args(argv + 1, argv + argc);
  {
    std::size_t i = 0;  // past the global flags
    while (i < args.size() && (args[i] == "--quiet" || args[i] == "-q")) ++i;
    if (i < args.size() && args[i].size() > 1 && args[i][0] == '-' && args[i] != "--help" && args[i] != "-h" &&
        args[i] != "--version")
      args.insert(args.begin() + static_cast<std::ptrdiff_t>(i), "run");
  }
  if (args.empty()) {
    std::cout << app.help();
    return static_cast<int>(ExitCode::kBadInput);
  }
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse order
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "sphflood: error: " << e.what() << "\nRun 'sphflood --help' for usage.\n";
    return static_cast<int>(ExitCode::kBadInput);
  }
  if (quiet) log::set_level(log::Level::kError);

  try {
    if (info_cmd->parsed()) return cli::run_info(info);
    if (schema_cmd->parsed()) return cli::run_schema();
    if (bench_cmd->parsed()) return cli::run_bench(bench);
    if (verify_cmd->parsed()) return cli::run_verify(verify);
    if (ensemble_cmd->parsed()) {
      ensemble.quiet = quiet;
      return cli::run_ensemble(ensemble);
    }
    if (run_cmd->parsed()) {
      run.quiet = quiet;
      return cli::run_run(run);
    }
  } catch (const Error& e) {
    std::cerr << "sphflood: error: " << e.what() << '\n';
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::cerr << "sphflood: internal error: " << e.what() << " (please report this)\n";
    return 1;
  }
  return 0;
}
