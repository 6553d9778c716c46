// Run envelopes on the output grid, updated at every sample of the grid (GeoClaw's fgmax idea):
// maxima, arrival times and the time of the concentration maximum.
#pragma once

#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/io/raster_writer.hpp"

namespace sphflood::io {

// The time at which the straight line from (t0, v0) to (t1, v1) reaches `threshold`, for
// v0 < threshold <= v1: a first arrival between two samples of the grid, not at the later one.
inline double crossing_time(double t0, double v0, double t1, double v1, double threshold) {
  return t0 + (t1 - t0) * (threshold - v0) / (v1 - v0);
}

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
  // The same in parts: begin(t) once per sample, then update() for some of the reached cells
  // (GridSampler::StripVisitor: one strip's cells), strips in parallel.
  void begin(double t);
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
  // Each cell's depth and C at the last sample that reached it (0 where dry) and that sample's
  // time, so that the arrivals are interpolated between the previous sample and this one.
  std::vector<double> seen_t_, seen_depth_, seen_conc_;
  double previous_t_ = std::numeric_limits<double>::quiet_NaN(), current_t_ = previous_t_;
};

}  // namespace sphflood::io
