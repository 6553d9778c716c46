// Refinement zones of a scene: [[refine_zone]] tables (a polygon or a raster mask with the
// smoothing length asked for inside), their map-to-local resolution and the resolved-scene record.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/refine/refinement.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/terrain/geo_reference.hpp"
#include "sphflood/transport/sources.hpp"

namespace sphflood::scene {

// One zone as the user wrote it (map coordinates in the DEM's CRS, m).
struct RefineZoneSpec {
  std::string name;             // given, or "refine_zone N"
  std::vector<Vec2> polygon;    // map vertices (>= 3, even-odd rule), or empty for a mask
  std::filesystem::path mask;   // raster: cells > 0 (not nodata) are inside; relative to the scene
  double h = 0.0;               // m, > 0: particles inside split where h_eq > h
  std::string origin;           // "scene 'f' line 12", for messages
};

// Reads every [[refine_zone]] table: keys name, polygon = [[x, y], ...] | mask = "file.tif",
// h_m (required, > 0). Unknown keys, both or neither region, fewer than 3 vertices, collinear
// vertices, a missing or non-positive h_m are InputErrors naming the file, the zone, its line
// and the fix. No table: an empty vector.
std::vector<RefineZoneSpec> load_refine_zones(const std::filesystem::path& scene_file);

// The specs as refinement zones in the DEM's local frame; `read_mask` reads a mask raster onto
// the DEM grid (io::read_source_mask bound to the DEM) and is called only for mask zones.
using ZoneMaskReader = std::function<transport::MaskGrid(const std::filesystem::path& file)>;
std::vector<refine::RefinementZone> resolve_refine_zones(const std::vector<RefineZoneSpec>& specs,
                                                         const terrain::GeoReference& dem,
                                                         const ZoneMaskReader& read_mask);

// Every refinement setting of a run: the refine.* keys of `sc` (refine.zones boxes
// "X0,Y0,X1,Y1,H;..." in map units, made local), then the [[refine_zone]] tables `specs`;
// validated when refine.enabled. InputError naming the key or zone otherwise.
refine::RefinementSettings refinement_settings(const Scene& sc, const terrain::GeoReference& geo,
                                               const std::vector<RefineZoneSpec>& specs,
                                               const ZoneMaskReader& read_mask);

// The specs as [[refine_zone]] tables (map coordinates, absolute mask paths, numbers that read
// back bit for bit) for the resolved scene; "" for none.
std::string refine_zones_to_toml(const std::vector<RefineZoneSpec>& specs);

}  // namespace sphflood::scene
