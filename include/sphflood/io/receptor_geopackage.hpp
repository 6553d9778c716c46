// Receptors as a GeoPackage (receptors.gpkg): a point layer and their results per species in a
// related table, beside gauges.gpkg.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sphflood::io {

// One species' passage at a receptor (NaN: never, or not yet back below).
struct ReceptorResultRow {
  std::string species;
  double threshold = 0.0;  // kg/m^3
  bool reached = false;
  double first_above = 0.0, peak = 0.0, peak_time = 0.0, back_below = 0.0;  // s, kg/m^3, s, s
  double duration = 0.0, dose = 0.0;                                         // s, kg s/m^3
};

// A receptor drawn as a point: the point itself, a disc's centre or a polygon's centroid.
struct ReceptorPoint {
  std::string name, shape;  // shape: "point", "disc" or "polygon"
  double x = 0.0, y = 0.0;  // the DEM's map coordinates
  double area = 0.0;        // m^2 of a disc or polygon; 0 for a point
  std::vector<ReceptorResultRow> results;
};

// Writes `path` through OGR's GPKG driver:
//   - layer "receptors": one point per receptor in the CRS `crs_wkt`, with name, shape, area_m2
//     (NULL for a point) and reached (any species above its threshold);
//   - attribute table "receptor_results": one row per receptor and species, with receptor_fid
//     (the receptors layer's fid), receptor, species, threshold_kg_m3, reached, first_above_s,
//     peak_kg_m3, peak_time_s, back_below_s, duration_above_s, dose_kg_s_m3 (NULL: never).
// Written under a hidden temporary name and renamed when complete; throws Error.
void write_receptor_geopackage(const std::filesystem::path& path, const std::string& crs_wkt,
                               const std::vector<ReceptorPoint>& receptors);

}  // namespace sphflood::io
