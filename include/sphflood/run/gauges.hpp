// Gauges: named points where depth, speed and C are recorded at every output time, with per-run
// maxima and arrival times tracked every step.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/terrain/bed.hpp"

namespace sphflood::run {

struct Gauge {
  std::string name;
  Vec2 map;    // DEM map coordinates
  Vec2 local;  // solver coordinates
};

// Parses "NAME,X,Y;NAME,X,Y" (the --gauge flags joined) and a CSV file of name,x,y (optional
// header line); InputError naming the entry for malformed text, duplicate names or points
// outside the DEM's valid cells.
std::vector<Gauge> parse_gauges(const std::string& list, const std::filesystem::path& csv,
                                const terrain::Dem& dem);

class GaugeRecorder {
 public:
  GaugeRecorder(std::vector<Gauge> gauges, const terrain::BedSampler& bed, double dry_depth,
                double arrival_conc, double flood_depth);

  bool empty() const { return gauges_.empty(); }
  // The names of species 1, 2, ... (ParticleFields::species): each gets its own columns in
  // gauges.csv (concentration and maximum); gauges.gpkg keeps the first species. Call before
  // the first track(); none by default.
  void set_species(std::vector<std::string> names);
  // Every step: maxima and arrivals.
  void track(const io::ParticleFields& p, double t);
  // At output times: one row per gauge.
  void record(const io::ParticleFields& p, double t);
  // gauges.csv: the time series, then a summary block per gauge.
  void write_csv(const std::filesystem::path& path) const;
  // gauges.gpkg: the points in the CRS `crs_wkt` with their summaries, the series related.
  void write_geopackage(const std::filesystem::path& path, const std::string& crs_wkt) const;

  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

 private:
  struct Row {
    double t, depth, speed, conc;
    bool wet;
  };
  // Every gauge's sample from p into samples_.
  void sample_all(const io::ParticleFields& p);

  std::vector<Gauge> gauges_;
  std::vector<double> bed_;  // bed elevation at each gauge
  double dry_depth_, arrival_conc_, flood_depth_;
  std::vector<std::vector<Row>> rows_;
  std::vector<double> max_level_, max_conc_, arrival_, flood_arrival_;  // NaN: never
  io::ParticleBins bins_;                  // the particles of the last sample_all
  std::vector<io::PointSample> samples_;  // each gauge's sample from them
  // Species 1, 2, ...: per gauge k and species q at [k * species + q], the last sample's C (0
  // when dry), its maximum while wet (NaN: never), and the C of every output row, row-major.
  std::vector<std::string> species_;
  std::vector<double> species_samples_, species_max_;
  std::vector<std::vector<double>> species_rows_;
};

}  // namespace sphflood::run
