// forecast.qgz of a run: which of the run's files the QGIS project shows, grouped and timed.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include "sphflood/io/time_tag.hpp"
#include "sphflood/terrain/dem.hpp"

namespace sphflood::run::detail {

// What the project needs to know of a completed run.
struct RunFiles {
  const terrain::Dem* dem = nullptr;  // as the run read it (reprojected, averaged): dem.tif
  terrain::GeoReference grid;         // the output rasters' grid
  const std::vector<double>* max_depth = nullptr;  // on the grid, NaN where never wet
  std::vector<double> output_times;   // s, the snapshots written (summary.json's outputs_s)
  io::TimeTag tag{0.0, 0.0};          // the time tag of their file names
  double every = 1.0;                 // s, the output interval: the time slider's step
  std::int64_t start_s = 0;           // calendar time of t = 0 (run.start_time)
  bool gauges = false;                // gauges.gpkg was written
  bool receptors = false;             // receptors.gpkg was written
  std::string note;                   // in the title of a run that stopped early ("interrupted at t = 25 s")
};

// Writes dem.tif and dem.qml (the DEM drawn as a hillshade) and forecast.qgz into `dir`. QGIS
// opens it at the flooded area (with a margin), or the whole DEM if nothing was wet. From the top, the gauges and receptors, the concentration, depth and speed snapshots as temporal layers (one
// window per output time; speed hidden), the envelopes (hidden) and the terrain. The temporal
// controller steps from output time to output time over [0, last output + one interval]:
// QGIS 3.22 has no frame that starts at the end of the range, so the range runs one interval
// past the last output to reach it.
void write_forecast_project(const std::filesystem::path& dir, const RunFiles& run);

}  // namespace sphflood::run::detail
