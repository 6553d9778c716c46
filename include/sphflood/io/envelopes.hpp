// Run envelopes on the output grid, updated every step (GeoClaw's fgmax idea): maxima, arrival
// times and the time of the concentration maximum.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/io/raster_writer.hpp"

namespace sphflood::io {

struct EnvelopeThresholds {
  double arrival_conc = 0.01;  // kg/m^3: pollutant arrival when C >= this
  double flood_depth = 0.05;   // m: flood arrival when depth >= this
};

class Envelopes {
 public:
  // `bed` holds the bed elevation at every pixel centre of the sampler's grid (NaN: no bed).
  Envelopes(std::size_t cells, std::vector<double> bed, EnvelopeThresholds thresholds);

  // Folds in the state sampled at time t (s); visits only the cells the sampler reached.
  void update(const GridSampler& s, double t);
  // The same for some of those cells (GridSampler::StripVisitor: one strip's cells).
  void update(const GridSampler& s, std::span<const std::size_t> cells, double t);

  // max_concentration, time_of_max_concentration, arrival_time, max_depth, flood_arrival_time,
  // max_level as GeoTIFFs (nodata where never wet / never reached) with .qml styles.
  void write(const std::filesystem::path& dir, const terrain::GeoReference& grid) const;
  // The pollutant's name in the band descriptions ("pollutant" unless a [[pollutant]] names it).
  void name_pollutant(std::string name) { pollutant_ = std::move(name); }

  // Checkpoint state under "envelopes/".
  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

  const std::vector<double>& max_conc() const { return max_conc_; }
  const std::vector<double>& max_depth() const { return max_depth_; }
  const std::vector<double>& arrival() const { return arrival_; }
  const std::vector<double>& flood_arrival() const { return flood_arrival_; }

 private:
  std::vector<double> bed_;
  EnvelopeThresholds th_;
  std::string pollutant_ = "pollutant";
  // NaN where never wet / never reached.
  std::vector<double> max_conc_, time_max_conc_, arrival_, max_depth_, flood_arrival_, max_level_;
};

}  // namespace sphflood::io
