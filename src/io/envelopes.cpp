// Envelopes: per-pixel maxima and first-arrival times, tracked at every sample of the grid.
#include "sphflood/core/parallel_jobs.hpp"
#include "sphflood/io/envelopes.hpp"

#include <cmath>
#include <limits>

#include "sphflood/core/error.hpp"

namespace sphflood::io {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

RasterGrid to_grid(const terrain::GeoReference& geo, const std::vector<double>& v) {
  RasterGrid g;
  g.geo = geo;
  g.values.resize(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) g.values[k] = std::isnan(v[k]) ? kNodata : static_cast<float>(v[k]);
  return g;
}

void write_one(const std::filesystem::path& dir, const std::string& name, const terrain::GeoReference& geo,
               const std::vector<double>& v, const RasterMeta& meta, ColourRamp ramp) {
  const RasterGrid g = to_grid(geo, v);
  const auto path = dir / (name + ".tif");
  write_geotiff(path, g, meta);
  const auto [lo, hi] = value_range(g);
  write_qml(path, ramp, lo, hi > lo ? hi : lo + 1.0);
}
}  // namespace

Envelopes::Envelopes(std::size_t cells, std::vector<double> bed, EnvelopeThresholds thresholds)
    : bed_(std::move(bed)),
      th_(thresholds),
      max_conc_(cells, kNaN),
      time_max_conc_(cells, kNaN),
      arrival_(cells, kNaN),
      max_depth_(cells, kNaN),
      flood_arrival_(cells, kNaN),
      max_level_(cells, kNaN),
      seen_t_(cells, kNaN),
      seen_depth_(cells, 0.0),
      seen_conc_(cells, 0.0) {
  if (bed_.size() != cells) throw Error(ExitCode::kNumerical, "internal: envelope bed size mismatch");
}

void Envelopes::update(const GridSampler& s, double t) {
  begin(t);
  // Only the cells the sampler reached can be wet; each cell is its own, so strips run in parallel.
  const auto strips = static_cast<std::ptrdiff_t>(s.strip_count());
#pragma omp parallel for schedule(dynamic, 1) if (strips > 1)
  for (std::ptrdiff_t strip = 0; strip < strips; ++strip) update(s, s.reached(static_cast<std::size_t>(strip)), t);
}

void Envelopes::begin(double t) {
  previous_t_ = current_t_;
  current_t_ = t;
}

void Envelopes::update(const GridSampler& s, std::span<const std::size_t> cells, double t) {
  if (t != current_t_) throw Error(ExitCode::kNumerical, "internal: Envelopes::update without begin(t)");
  for (const std::size_t k : cells) {
    const bool wet = s.wet(k);
    const double d = wet ? s.depth(k) : 0.0, c = wet ? s.conc(k) : 0.0;
    // The previous sample's values: this cell's if it reached the cell, else dry (0).
    const bool seen = seen_t_[k] == previous_t_;
    const double d_before = seen ? seen_depth_[k] : 0.0, c_before = seen ? seen_conc_[k] : 0.0;
    seen_t_[k] = t, seen_depth_[k] = d, seen_conc_[k] = c;
    if (!wet) continue;
    // NaN compares false, so the first wet visit always sets the maxima.
    if (!(d <= max_depth_[k])) max_depth_[k] = d;
    if (!std::isnan(bed_[k]) && !(bed_[k] + d <= max_level_[k])) max_level_[k] = bed_[k] + d;
    if (!(c <= max_conc_[k])) {
      max_conc_[k] = c;
      time_max_conc_[k] = t;
    }
    // The first sample (no previous one) puts an arrival at its own time.
    const bool first = std::isnan(previous_t_);
    if (std::isnan(arrival_[k]) && c >= th_.arrival_conc)
      arrival_[k] = first ? t : crossing_time(previous_t_, c_before, t, c, th_.arrival_conc);
    if (std::isnan(flood_arrival_[k]) && d >= th_.flood_depth)
      flood_arrival_[k] = first ? t : crossing_time(previous_t_, d_before, t, d, th_.flood_depth);
  }
}

void Envelopes::write(const std::filesystem::path& dir, const terrain::GeoReference& grid) const {
  // Six independent GeoTIFFs, written side by side.
  run_jobs({
      [&] {
        write_one(dir, "max_concentration", grid, max_conc_, {"maximum " + pollutant_ + " concentration", "kg m-3"},
                  ColourRamp::kConcentration);
      },
      [&] {
        write_one(dir, "time_of_max_concentration", grid, time_max_conc_,
                  {"time of the maximum " + (pollutant_ == "pollutant" ? std::string() : pollutant_ + " ") + "concentration", "s"}, ColourRamp::kTime);
      },
      [&] {
        write_one(dir, "arrival_time", grid, arrival_,
                  {pollutant_ + " arrival time (C >= " + std::to_string(th_.arrival_conc) + " kg m-3)", "s"},
                  ColourRamp::kTime);
      },
      [&] { write_one(dir, "max_depth", grid, max_depth_, {"maximum water depth", "m"}, ColourRamp::kDepth); },
      [&] {
        write_one(dir, "flood_arrival_time", grid, flood_arrival_,
                  {"flood arrival time (depth >= " + std::to_string(th_.flood_depth) + " m)", "s"},
                  ColourRamp::kTime);
      },
      [&] {
        write_one(dir, "max_level", grid, max_level_, {"maximum water level (bed + depth)", "m"},
                  ColourRamp::kElevation);
      },
  });
}

void Envelopes::save(StateRecord& r) const {
  r.arrays["envelopes/max_conc"] = max_conc_;
  r.arrays["envelopes/time_max_conc"] = time_max_conc_;
  r.arrays["envelopes/arrival"] = arrival_;
  r.arrays["envelopes/max_depth"] = max_depth_;
  r.arrays["envelopes/flood_arrival"] = flood_arrival_;
  r.arrays["envelopes/max_level"] = max_level_;
  r.arrays["envelopes/seen_t"] = seen_t_;
  r.arrays["envelopes/seen_depth"] = seen_depth_;
  r.arrays["envelopes/seen_conc"] = seen_conc_;
  r.scalars["envelopes/previous_t"] = previous_t_;
  r.scalars["envelopes/current_t"] = current_t_;
}

void Envelopes::restore(const StateRecord& r) {
  // Named reads: a missing key or another length is bad input naming the file and the key.
  const auto get = [&](const char* key, std::vector<double>& v) { v = r.array(key, v.size()); };
  get("envelopes/max_conc", max_conc_);
  get("envelopes/time_max_conc", time_max_conc_);
  get("envelopes/arrival", arrival_);
  get("envelopes/max_depth", max_depth_);
  get("envelopes/flood_arrival", flood_arrival_);
  get("envelopes/max_level", max_level_);
  get("envelopes/seen_t", seen_t_);
  get("envelopes/seen_depth", seen_depth_);
  get("envelopes/seen_conc", seen_conc_);
  previous_t_ = r.scalar("envelopes/previous_t");
  current_t_ = r.scalar("envelopes/current_t");
}

}  // namespace sphflood::io
