// Gauges as a GeoPackage (gauges.gpkg): a point layer and their time series in a related table.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sphflood::io {

// One output time at a gauge; depth, speed and concentration mean nothing when it is dry.
struct GaugeSeriesRow {
  double t = 0.0;  // s
  bool wet = false;
  double depth = 0.0, speed = 0.0, conc = 0.0;  // m, m/s, kg/m^3
  std::vector<double> species_conc;             // kg/m^3 of each further species, in its order
};

// A gauge with its run summary (NaN: never reached or unknown) and its time series.
struct GaugePoint {
  std::string name;
  double x = 0.0, y = 0.0;  // the DEM's map coordinates
  double bed = 0.0, max_level = 0.0, max_conc = 0.0, arrival = 0.0, flood_arrival = 0.0;
  std::vector<GaugeSeriesRow> rows;
  std::vector<double> species_max;  // kg/m^3 of each further species (NaN: never wet)
};

// Writes `path` through OGR's GPKG driver:
//   - layer "gauges": one point per gauge in the CRS `crs_wkt`, with name, bed_m, max_level_m,
//     max_concentration_kg_m3, arrival_time_s and flood_arrival_time_s (NULL: never);
//   - attribute table "gauge_series": one row per gauge and output time, with gauge_fid (the
//     gauges layer's fid: the foreign key that relates the two), gauge (its name), time_s, wet,
//     depth_m, speed_m_s and concentration_kg_m3 (NULL when dry);
//   - for each further species in `species`, max_concentration_<name>_kg_m3 on the points and
//     concentration_<name>_kg_m3 in the series.
// The file is written under a hidden temporary name and renamed when complete; throws Error.
void write_gauge_geopackage(const std::filesystem::path& path, const std::string& crs_wkt,
                            const std::vector<GaugePoint>& gauges, const std::vector<std::string>& species = {});

}  // namespace sphflood::io
