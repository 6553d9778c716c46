// Envelopes of the pollutant species beyond the first (a run with several [[pollutant]] tables):
// per species, the maximum concentration, its time and the arrival time on the output grid,
// updated at every sample of the grid like io::Envelopes and written with the species name in file and band.
#pragma once

#include <filesystem>
#include <limits>
#include <span>
#include <string>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/io/raster_writer.hpp"

namespace sphflood::io {

class SpeciesEnvelopes {
 public:
  // `names[s]` names species s + 1 (GridSampler::species_conc(s, k)); arrival when C >= arrival_conc.
  SpeciesEnvelopes(std::size_t cells, std::vector<std::string> names, double arrival_conc);

  bool empty() const { return names_.empty(); }
  // begin(t) once per sample, then update() for the cells one strip of the sampler reached
  // (the sampler's StripVisitor), strips in parallel; arrivals interpolated as io::Envelopes'.
  void begin(double t);
  void update(const GridSampler& s, std::span<const std::size_t> cells, double t);

  // max_concentration_<name>, time_of_max_concentration_<name>, arrival_time_<name> (.tif + .qml)
  // per species; nodata where never wet / never reached.
  void write(const std::filesystem::path& dir, const terrain::GeoReference& grid) const;

  // Checkpoint under "envelopes/species/<name>/".
  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

  const std::vector<std::string>& names() const { return names_; }
  const std::vector<double>& max_conc(std::size_t s) const { return fields_[s].max_conc; }
  const std::vector<double>& arrival(std::size_t s) const { return fields_[s].arrival; }

 private:
  struct Fields {
    std::vector<double> max_conc, time_max_conc, arrival;  // NaN: never wet / never reached
    std::vector<double> seen_conc;  // C at the last sample that reached the cell (0: dry)
  };
  std::vector<double> seen_t_;  // that sample's time per cell
  double previous_t_ = std::numeric_limits<double>::quiet_NaN(), current_t_ = previous_t_;
  std::vector<std::string> names_;
  double arrival_conc_;
  std::vector<Fields> fields_;
};

}  // namespace sphflood::io
