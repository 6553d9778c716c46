// A QGIS project (.qgz) of files in one folder: styled raster layers, temporal snapshot series,
// a point layer, the CRS, the canvas extent and the temporal controller's range and step.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sphflood/terrain/geo_reference.hpp"

namespace sphflood::io {

// A span of simulated time in whole milliseconds from the run's start (t = 0), both ends
// included: QGIS reads a layer's fixed temporal range as closed and keeps milliseconds.
struct TimeWindow {
  std::int64_t begin_ms = 0, end_ms = 0;
};

// A raster in the project's folder, drawn as the .qml beside it says.
struct ProjectRaster {
  std::string file;                   // relative to the project, e.g. "depth_t000060.tif"
  std::string name;                   // the layer name QGIS lists
  std::optional<TimeWindow> window;   // set: a temporal layer, drawn only in this window
};

// A group of the layer tree; the first layer is drawn on top.
struct ProjectGroup {
  std::string name;
  bool visible = true;
  std::vector<ProjectRaster> layers;
};

// A GeoPackage point layer in the project's folder, drawn as labelled markers.
struct ProjectPoints {
  std::string file;   // "gauges.gpkg"
  std::string layer;  // the layer inside it, "gauges"
  std::string label_field;
  std::string marker = "triangle";      // a QGIS simple-marker shape
  std::string fill = "255,255,255,255";  // its fill colour, R,G,B,A
};

struct QgisProject {
  std::string title;
  terrain::GeoReference grid;              // the project CRS (WKT)
  std::array<double, 4> view{};            // the map extent QGIS opens at: min x, min y, max x, max y
  std::int64_t start_s = 0;                // calendar time of t = 0, seconds since 1970 (UTC)
  TimeWindow range;                        // the temporal controller's range
  double step_s = 1.0;                     // the temporal controller's step
  std::vector<ProjectPoints> points;       // drawn above every group, the first on top
  std::vector<ProjectGroup> groups;        // the top group first
};

// The windows of a series of snapshots at increasing times t_0 < t_1 < ... (s): snapshot k
// holds from 1 ms after t_k to 1 ms before t_k+1, and the last for as long as the gap before it.
// The temporal controller's frames run from one output time to the next, [t_k, t_k+1), and
// QGIS 3.22 draws a layer whose closed window merely touches a frame's start or end (it tests
// the layer's window against the frame, ignoring that the frame leaves out its end), so a
// millisecond on either side keeps exactly one snapshot in each frame. Outputs less than
// 2 ms apart cannot be told apart so: such a window is the single millisecond after t_k.
std::vector<TimeWindow> snapshot_windows(const std::vector<double>& times_s);

// The project as QGIS project XML (.qgs). Every raster layer carries the <pipe> of the .qml
// beside its file in `dir`, every path is relative ("./depth_t000060.tif", the project's
// paths setting "relative"), so the folder can be moved or zipped. Throws Error naming a .qml
// that cannot be read.
std::string project_xml(const QgisProject& project, const std::filesystem::path& dir);

// Writes `path` (e.g. forecast.qgz) as QGIS stores a .qgz: a zip holding `<stem>.qgs`, here
// `qgs_xml`. The zip is written by libzip under a hidden temporary name in the same folder and
// renamed when complete. Throws Error naming the file on failure.
void write_qgz(const std::filesystem::path& path, const std::string& qgs_xml);

}  // namespace sphflood::io
