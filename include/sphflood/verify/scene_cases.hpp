// Verification cases that run a scene file through the forecast (sphflood run's path: scene,
// DEM, initial-depth raster, gauges, gauges.csv) and compare its gauges with laboratory
// measurements. They live in sphflood_io (they need GDAL) and join verify::cases() through
// register_scene_cases().
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sphflood::verify {

// Adds the cases that need sphflood_io (lab-isolated-obstacle, the envelope-* cases) to cases(); call before cases() is first
// used. Idempotent.
void register_scene_cases();

// Scene assignments ("key=value", as --set) applied to every scene-based case after its scene
// file and the case's own settings (`sphflood verify --set`); e.g. swe.pressure=variational.
void set_scene_assignments(std::vector<std::string> assignments);
const std::vector<std::string>& scene_assignments();

namespace lab {

// The isolated-obstacle dam break of Soares-Frazao and Zech (2007), J. Hydraulic Res. 45 (Extra
// Issue) 27-36: tests/data/lab_isolated_obstacle (or $SPHFLOOD_LAB_DATA).
std::filesystem::path isolated_obstacle_dir();

// Initial depth of the downstream layer, and the arrival threshold 0.01 m above it (m).
inline constexpr double kLayerDepth = 0.02;
inline constexpr double kArrivalDepth = kLayerDepth + 0.01;
// Interval of the modelled gauge series (s).
inline constexpr double kSeriesEvery = 0.05;

struct GaugeScore {
  std::string name;
  double rms = 0.0;                 // m, model - measured over [0, duration]
  double peak_model = 0.0, peak_measured = 0.0;            // m
  double peak_time_model = 0.0, peak_time_measured = 0.0;  // s
  double arrival_model = 0.0, arrival_measured = 0.0;      // s; NaN where never reached
  double arrival_error = 0.0;       // |model - measured| / measured; NaN for G6 (reservoir)
};

struct LabOptions {
  double spacing = 0.1;     // fluid particle spacing (m)
  double duration = 30.0;   // s (the records cover 30 s)
  std::vector<std::string> assignments;  // --set key=value, applied last
  std::filesystem::path data_dir;        // empty: isolated_obstacle_dir()
};

struct LabRun {
  std::vector<GaugeScore> gauges;  // G1..G6 in the scene's order
  std::string pressure;            // swe.pressure as resolved
  std::size_t particles = 0;       // fluid particles at the end
  long steps = 0;
  double water_residual = 0.0;     // relative water balance residual of summary.json
  double wall_s = 0.0;             // the forecast run's own wall time
};

// Runs the scene through run::run_forecast in a scratch folder (removed afterwards), reads its
// gauges.csv and summary.json and scores every gauge against gaugeN_depth_measured.csv.
LabRun run_isolated_obstacle(const LabOptions& options);

// Reads a forecast's gauges.csv: the depth series of each gauge (in file order) and the
// flood_arrival_time_s of its summary block (NaN when empty). Throws InputError when the file or
// one of its columns is missing.
struct GaugeSeries {
  std::string name;
  std::vector<double> t, depth;
  double flood_arrival = 0.0;
};
std::vector<GaugeSeries> read_gauges_csv(const std::filesystem::path& csv);

}  // namespace lab
}  // namespace sphflood::verify
