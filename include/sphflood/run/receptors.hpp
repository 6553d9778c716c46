// Receptors (drinking-water intakes): the concentration at a point, a disc or a polygon sampled
// every step, and per receptor and species when it first rose above its threshold, its peak,
// when it fell back below, how long it stayed above and the dose (integral of C dt).
#pragma once

#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/io/receptor_geopackage.hpp"
#include "sphflood/scene/receptors.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"

namespace sphflood::run {

// One species' passage past one receptor's threshold, from C sampled at the steps' ends t_k.
// "Above" is C >= threshold (as the arrival envelope). first_above is the first t_k above;
// back_below the first t_k below after the last t_k above (NaN while still above or never
// reached); duration the sum of t_k - t_(k-1) over the intervals starting above; dose the
// trapezoidal sum of (C_(k-1) + C_k) / 2 (t_k - t_(k-1)); peak the largest C and its first time.
class Exceedance {
 public:
  explicit Exceedance(double threshold) : threshold_(threshold) {}

  // The concentration c (kg/m^3) at time t (s), t later than the last one.
  void add(double c, double t);

  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  double threshold() const { return threshold_; }
  bool reached() const { return !std::isnan(first_above_); }
  bool above() const { return last_c_ >= threshold_; }  // at the last time added
  double first_above() const { return first_above_; }
  double back_below() const { return back_below_; }
  double peak() const { return peak_; }
  double peak_time() const { return peak_time_; }
  double duration() const { return duration_; }
  double dose() const { return dose_; }
  int episodes() const { return episodes_; }  // separate spells above

  // The state as numbers (checkpoint) and back.
  std::vector<double> state() const;
  void set_state(const std::vector<double>& s);

 private:
  double threshold_;
  double first_above_ = kNaN, back_below_ = kNaN, peak_ = kNaN, peak_time_ = kNaN;
  double duration_ = 0.0, dose_ = 0.0;
  double last_c_ = kNaN, last_t_ = kNaN;
  int episodes_ = 0;
};

// The receptors of a run, placed on the DEM and the output grid. A point is sampled from the
// particles around it (io::sample_point, as the gauges); a disc or polygon is the maximum C over
// the wet output cells whose centres lie inside it (the cell holding its centre when it is
// smaller than a cell), read from the grid the envelopes sample anyway: no particle sum per
// receptor. Dry: C = 0.
class ReceptorMonitor {
 public:
  // InputError naming the receptor when a point lies outside the DEM or on nodata, or an area
  // covers no valid cell of the output grid.
  ReceptorMonitor(std::vector<scene::ReceptorSpec> specs, const terrain::Dem& dem, const terrain::GeoReference& grid,
                  const terrain::BedSampler& bed, double dry_depth);

  bool empty() const { return receptors_.empty(); }
  // Every step, once `grid` holds the step's sample of the particles `p`.
  void track(const io::GridSampler& grid, const io::ParticleFields& p, double t);

  // The results, one entry per receptor with one per species (today "pollutant"): the list of
  // summary.json and receptors.json. Times never reached are null, with reached: false.
  nlohmann::json results() const;
  // receptors.json and receptors.csv (a row per receptor and species; empty: never).
  void write_json(const std::filesystem::path& path) const;
  void write_csv(const std::filesystem::path& path) const;
  // The receptors as points with their results (receptors.gpkg): a disc at its centre, a
  // polygon at its area centroid, in map coordinates.
  std::vector<io::ReceptorPoint> points() const;
  // One line per receptor for the console: reached when, or not reached.
  std::vector<std::string> console_lines() const;

  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

  // Tests: the species' passages of receptor k, and its output cells (empty for a point).
  const std::vector<Exceedance>& passages(std::size_t k) const { return passages_[k]; }
  const std::vector<std::size_t>& cells(std::size_t k) const { return receptors_[k].cells; }

 private:
  struct Placed {
    scene::ReceptorSpec spec;
    Vec2 local{0.0, 0.0};            // point: solver coordinates
    double bed = 0.0;                // point: bed elevation (m)
    std::vector<std::size_t> cells;  // disc, polygon: output cells inside
  };
  // Receptor k's concentration now (kg/m^3).
  double concentration(std::size_t k, const io::GridSampler& grid, const io::ParticleFields& p);

  std::vector<Placed> receptors_;
  std::vector<std::string> species_;                // names; index s of passages_[k][s]
  std::vector<std::vector<Exceedance>> passages_;   // [receptor][species]
  double dry_depth_;
  bool any_point_ = false;
  io::ParticleBins bins_;
  std::vector<std::uint32_t> near_;
};

}  // namespace sphflood::run
