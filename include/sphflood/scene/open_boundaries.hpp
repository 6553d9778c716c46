// Open boundaries in a scene: [[open_boundary]] tables, the --inflow / --outflow flags, map-to-local
// resolution with the inward side found from the DEM, and the resolved-scene record.
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "sphflood/boundaries/open_boundary.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/terrain/geo_reference.hpp"

namespace sphflood::scene {

// A boundary quantity as written: absent, a number, or a CSV hydrograph (time_s, value).
struct SeriesSpec {
  bool given = false;
  double value = 0.0;         // when csv is empty
  std::filesystem::path csv;  // absolute (relative paths are resolved from the scene's folder)
  bool is_table() const { return !csv.empty(); }
  boundaries::TimeSeries to_series() const;  // reads the CSV (InputError naming it)
};

// One open boundary as the user wrote it, in map coordinates of the DEM's CRS.
struct OpenBoundarySpec {
  std::string name;    // given, or "open boundary N" / "--inflow TEXT"
  std::string origin;  // where it was declared, for messages
  boundaries::OpenBoundaryKind kind = boundaries::OpenBoundaryKind::kInflow;
  Vec2 start{0.0, 0.0}, end{0.0, 0.0};  // the line, m (map)
  std::optional<Vec2> inside;           // a map point on the domain side; default: from the DEM
  SeriesSpec depth, velocity, discharge, concentration;
  boundaries::DischargeUnit discharge_unit = boundaries::DischargeUnit::kTotal;
  int layers = 2;
};

// Reads every [[open_boundary]] table of a scene file. Keys: name; kind = "inflow" | "outflow";
// line = [[x0, y0], [x1, y1]] (map, m); inside = [x, y] (optional); depth (m), velocity (m/s,
// normal, positive into the domain), discharge (m^3/s, or m^2/s with discharge_unit =
// "per_width"), concentration (kg/m^3, inflow) — each a number or a CSV file name; layers.
// The combination is checked here (OpenBoundary::validate) with the table's place in every
// message. No table: an empty vector.
std::vector<OpenBoundarySpec> load_open_boundaries(const std::filesystem::path& scene_file);

// --inflow X0,Y0,X1,Y1,Q[,C]: an inflow line with a constant total discharge Q (m^3/s) and
// concentration C (kg/m^3, default 0). --outflow X0,Y0,X1,Y1[,D]: a free outflow (zero
// gradient), or one that holds the depth D (m).
OpenBoundarySpec parse_inflow_flag(const std::string& text);
OpenBoundarySpec parse_outflow_flag(const std::string& text);

// The boundary in the run's local frame (GeoReference::to_local), oriented with the domain on
// its left (boundaries::OpenBoundary's convention). The inward side is the side of `inside`
// when given; otherwise the side where `in_domain(local point)` holds more often, probed at 5
// stations along the line out to 40 `probe` steps on each side. InputError naming the boundary
// when the line is shorter than `probe`, when its midpoint lies outside the DEM extent, or when
// both sides hold the domain alike (then `inside` is asked for).
boundaries::OpenBoundary resolve_open_boundary(const OpenBoundarySpec& spec, const terrain::GeoReference& dem,
                                               const std::function<bool(const Vec2&)>& in_domain, double probe);

// The specs as [[open_boundary]] tables (map coordinates, absolute CSV paths, numbers that read
// back bit for bit), to append to the resolved scene; "" for none.
std::string open_boundaries_to_toml(const std::vector<OpenBoundarySpec>& specs);

}  // namespace sphflood::scene
