// Receptors of a scene (drinking-water intakes and the like): [[receptor]] tables, the
// --receptor flag and the resolved-scene record.
#pragma once

#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "sphflood/core/types.hpp"

namespace sphflood::scene {

enum class ReceptorShape { kPoint, kDisc, kPolygon };

// The name of today's one pollutant: receptor thresholds and results are kept per species
// under this name, so that several species can be added beside it.
inline constexpr const char* kDefaultSpecies = "pollutant";

// One receptor as the user wrote it: map coordinates in the DEM's CRS (m), not yet local.
struct ReceptorSpec {
  std::string name;
  ReceptorShape shape = ReceptorShape::kPoint;
  Vec2 centre{0.0, 0.0};      // point or disc: map x, y (m)
  double radius = 0.0;        // disc: m, > 0
  std::vector<Vec2> polygon;  // polygon: map vertices (m), >= 3, even-odd rule
  // Concentration threshold of the pollutant (kg/m^3, > 0); NaN: the run's arrival threshold
  // (output.arrival_threshold), filled in by resolve_receptor_thresholds.
  double threshold = std::numeric_limits<double>::quiet_NaN();
  // Per-species thresholds (kg/m^3, > 0) by [[pollutant]] name, from `thresholds = {name = C}`;
  // a species not named here has `threshold`.
  std::map<std::string, double> species_thresholds;
  std::string origin;  // where it was declared, for messages: "scene 'f' line 12: [[receptor]] #1"
};

// Reads every [[receptor]] table of a scene file. Keys: name (required), x, y (a point), with
// radius (a disc) | polygon = [[x, y], ...]; threshold_kg_m3 (> 0, default the run's arrival
// threshold); thresholds = {species = kg/m^3, ...} per [[pollutant]]. Unknown keys, a missing name, both or neither region, radius <= 0, fewer than 3
// vertices, a threshold <= 0 are InputErrors naming the file, the receptor, its line and the fix.
// No [[receptor]] table: an empty vector.
std::vector<ReceptorSpec> load_receptors(const std::filesystem::path& scene_file);

// Parses the command-line flag `--receptor NAME,X,Y[,THRESHOLD]` (map coordinates in m, the
// threshold in kg/m^3): a point receptor.
ReceptorSpec parse_receptor_flag(const std::string& text);

// Gives every receptor without a threshold the run's arrival threshold; InputError for two
// receptors with one name, or a per-species threshold naming none of `species` (the run's
// [[pollutant]] names; empty: the one default pollutant, which takes no per-species threshold).
void resolve_receptor_thresholds(std::vector<ReceptorSpec>& specs, double arrival_threshold,
                                 const std::vector<std::string>& species = {});

// The specs as [[receptor]] tables (map coordinates, numbers that read back bit for bit) for the
// resolved scene; "" for none.
std::string receptors_to_toml(const std::vector<ReceptorSpec>& specs);

}  // namespace sphflood::scene
