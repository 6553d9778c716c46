// Pollutant species of a scene: [[pollutant]] tables with first-order decay, the Arrhenius
// temperature correction and decay chains, resolved into the run's species, and their record.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "sphflood/transport/decay.hpp"

namespace sphflood::scene {

// One [[pollutant]] as the user wrote it.
struct PollutantSpec {
  std::string name;            // letters, digits, '_' and '-'; names files, bands and checkpoint keys
  std::string unit = "kg/m3";  // for band descriptions and legends (the solver works in kg/m^3)
  double decay_rate = 0.0;     // 1/s at 20 degC (k20); 0: conservative
  double half_life = 0.0;      // s, when the rate was given as a half-life (k20 = ln 2 / half_life)
  double theta = 1.0;          // Arrhenius factor of k(T) = k20 theta^(T - 20); 1: no correction
  std::string daughter;        // the [[pollutant]] its decay forms; empty for none
  double yield = 1.0;          // kg of daughter per kg decayed
  std::string origin;          // "scene 'f' line 12: [[pollutant]] #1"
};

// Reads every [[pollutant]] table. Keys: name (required), unit, decay_rate_s (1/s) |
// half_life_s (s), theta, daughter, yield. Unknown keys, a bad name, both rates, a negative rate,
// a half-life <= 0, theta <= 0, yield < 0, a yield without a daughter are InputErrors naming the
// file, the table, its line and the fix. No table: an empty vector (one conservative pollutant).
std::vector<PollutantSpec> load_pollutants(const std::filesystem::path& scene_file);

// The run's species in table order, with k at the water temperature (degC) and the daughters
// as indices. InputError for two pollutants with one name, a daughter that is not a later
// [[pollutant]] (a chain is written parent first, which also rules out cycles) or itself.
std::vector<transport::Species> resolve_pollutants(const std::vector<PollutantSpec>& specs, double temperature_c);

// The species index of a source's `pollutant` (empty: 0); InputError naming the source
// (`who`) and the known names when there is no such [[pollutant]].
std::size_t species_index(const std::vector<PollutantSpec>& specs, const std::string& pollutant, const std::string& who);

// The specs as [[pollutant]] tables for the resolved scene; "" for none.
std::string pollutants_to_toml(const std::vector<PollutantSpec>& specs);

}  // namespace sphflood::scene
