// Pollutant sources in a scene: [[source]] tables, the --source flag, map-to-local resolution and
// the resolved-scene record.
#pragma once

#include <filesystem>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "sphflood/boundaries/spill.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/terrain/geo_reference.hpp"
#include "sphflood/transport/sources.hpp"

namespace sphflood::scene {

enum class SourceShape { kDisc, kPolygon, kMask };

// One source as the user wrote it: map coordinates in the DEM's CRS (m), not yet local.
struct SourceSpec {
  std::string name;  // given, or "source N" (scene) / "--source TEXT" (flag)
  SourceShape shape = SourceShape::kDisc;
  Vec2 centre{0.0, 0.0};       // disc: map x, y (m)
  double radius = 0.0;         // disc: m, > 0
  std::vector<Vec2> polygon;   // polygon: map vertices (m), >= 3, even-odd rule
  std::filesystem::path mask;  // mask: raster path (relative ones resolved from the scene folder)
  bool continuous = false;     // false: instantaneous c0; true: rate over [start, end]
  double c0 = 1.0;             // kg/m^3, instantaneous increment
  double rate = 0.0;           // kg/s, continuous
  double start = 0.0;          // s, release time (instantaneous) or start (continuous)
  double end = std::numeric_limits<double>::infinity();  // s, continuous; inf: until the run ends
  // A spill that brings its own liquid (disc only): water carrying c0, a volume released at
  // `start` or a rate over [start, start + spill_duration]; 0 when the source only adds pollutant.
  double spill_volume = 0.0;    // m^3
  double spill_rate = 0.0;      // m^3/s
  double spill_duration = 0.0;  // s
  bool spills() const { return spill_volume > 0.0 || spill_rate > 0.0; }
  // The [[pollutant]] it releases, by name; empty: the first (the one pollutant of a run
  // without [[pollutant]] tables).
  std::string pollutant;
  std::string origin;  // where it was declared, for messages: "scene 'f' line 12"
};

// Reads every [[source]] table of a scene file (the file is parsed again with toml++; Scene::
// load_file skips the top-level `source` array). Keys: x, y, radius (disc) | polygon = [[x, y],
// ...] | mask = "file.tif"; c0 (kg/m^3, instantaneous, default 1.0) | rate (kg/s, continuous);
// start, end (s); name; spill_volume_m3 | spill_rate_m3_s with spill_duration_s (a disc's own
// liquid); pollutant (a [[pollutant]] name). Unknown keys, a missing radius, two regions, both c0 and rate, end <
// start, radius <= 0, fewer than 3 polygon vertices and the like are InputErrors naming the
// file, the source number, its line and the fix. No [[source]] table: an empty vector.
std::vector<SourceSpec> load_sources(const std::filesystem::path& scene_file);

// Parses the command-line flag `--source x,y,r[,c0]` (map coordinates and radius in m, c0 in
// kg/m^3, default 1.0): an instantaneous disc released at t = 0.
SourceSpec parse_source_flag(const std::string& text);

// Makes the one --source flag a spill: `volume` (--spill-volume V, m^3) or `rate` (--spill-rate
// Q,T: m^3/s over T s); empty strings leave the sources as they are. InputError for both, a value
// that is not a positive finite number, a rate without its duration, or not exactly one --source.
void apply_spill_flags(std::vector<SourceSpec>& flag_sources, const std::string& volume, const std::string& rate);

// The spill's liquid as a boundaries::SpillRelease in the DEM's local frame.
boundaries::SpillRelease spill_release(const SourceSpec& source, const terrain::GeoReference& dem);

// Reads a mask raster onto the DEM grid (io::read_source_mask bound to the DEM): the scene layer
// does not depend on GDAL, so the caller passes the reader.
using MaskReader = std::function<transport::MaskGrid(const std::filesystem::path& file)>;

// Converts the specs to transport sources in the DEM's local frame (GeoReference::to_local).
// A source whose region lies entirely outside the DEM extent is an InputError naming the source
// and its map coordinates (it could never meet water: usually swapped x/y or another CRS).
// `read_mask` is called only for mask sources; it may be empty when there are none.
std::vector<transport::Source> resolve_sources(const std::vector<SourceSpec>& specs,
                                               const terrain::GeoReference& dem,
                                               const MaskReader& read_mask);

// The specs as [[source]] tables (map coordinates, absolute mask paths, numbers that read back
// bit for bit), to append to scene_resolved.toml so that it reproduces the run; "" for none.
std::string sources_to_toml(const std::vector<SourceSpec>& specs);

}  // namespace sphflood::scene
