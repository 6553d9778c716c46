// sphflood command line: argument parsing and exit codes; the work is in the subcommands.
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>

#include "sphflood/cli/commands.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/version.hpp"

namespace {

constexpr const char* kExitCodes =
    "Exit codes: 0 success; 2 bad input or usage (nothing computed, nothing written);\n"
    "            3 numerical failure (diagnosis printed); 1 unexpected internal error.\n"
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
  info_cmd->add_option("--bed-spacing", info.bed_spacing,
                       "Average the bed onto a coarser grid of this spacing (m)");
  info_cmd->add_option("--out", info.out,
                       "Also write bed_elevation.tif, bed_slope.tif, info.json and the resolved "
                       "scene into this folder");
  info_cmd->add_flag("--json", info.json, "Print the summary as JSON");
  info_cmd->add_flag("--quiet,-q", quiet, "Only print errors");
  info_cmd->footer(kExitCodes);

  CLI::App* schema_cmd = app.add_subcommand("schema", "Print every scene key as a Markdown table");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    std::cerr << "sphflood: error: " << e.what() << "\nRun 'sphflood --help' for usage.\n";
    return static_cast<int>(ExitCode::kBadInput);
  }
  if (quiet) log::set_level(log::Level::kError);

  try {
    if (info_cmd->parsed()) return cli::run_info(info);
    if (schema_cmd->parsed()) return cli::run_schema();
  } catch (const Error& e) {
    std::cerr << "sphflood: error: " << e.what() << '\n';
    return static_cast<int>(e.code());
  } catch (const std::exception& e) {
    std::cerr << "sphflood: internal error: " << e.what() << " (please report this)\n";
    return 1;
  }
  return 0;
}
