// Envelopes of the pollutant species beyond the first: maximum C, its time and arrival per species.
#include "sphflood/io/species_envelopes.hpp"

#include <cmath>
#include <functional>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/core/parallel_jobs.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/io/envelopes.hpp"

namespace sphflood::io {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

void write_field(const std::filesystem::path& dir, const std::string& file, const terrain::GeoReference& geo,
                 const std::vector<double>& v, const RasterMeta& meta, ColourRamp ramp) {
  RasterGrid g;
  g.geo = geo;
  g.values.resize(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) g.values[k] = std::isnan(v[k]) ? kNodata : static_cast<float>(v[k]);
  const auto path = dir / (file + ".tif");
  write_geotiff(path, g, meta);
  const auto [lo, hi] = value_range(g);
  write_qml(path, ramp, lo, hi > lo ? hi : lo + 1.0);
}
}  // namespace

SpeciesEnvelopes::SpeciesEnvelopes(std::size_t cells, std::vector<std::string> names, double arrival_conc)
    : names_(std::move(names)), arrival_conc_(arrival_conc) {
  fields_.resize(names_.size(), Fields{std::vector<double>(cells, kNaN), std::vector<double>(cells, kNaN),
                                       std::vector<double>(cells, kNaN), std::vector<double>(cells, 0.0)});
  seen_t_.assign(names_.empty() ? 0 : cells, kNaN);
}

void SpeciesEnvelopes::begin(double t) {
  previous_t_ = current_t_;
  current_t_ = t;
}

void SpeciesEnvelopes::update(const GridSampler& s, std::span<const std::size_t> cells, double t) {
  if (t != current_t_) throw Error(ExitCode::kNumerical, "internal: SpeciesEnvelopes::update without begin(t)");
  const bool first = std::isnan(previous_t_);
  for (const std::size_t k : cells) {
    const bool wet = s.wet(k), seen = seen_t_[k] == previous_t_;
    seen_t_[k] = t;
    for (std::size_t q = 0; q < fields_.size(); ++q) {
      Fields& f = fields_[q];
      const double c = wet ? s.species_conc(q, k) : 0.0, c_before = seen ? f.seen_conc[k] : 0.0;
      f.seen_conc[k] = c;
      if (!wet) continue;
      // NaN compares false, so the first wet visit sets the maximum.
      if (!(c <= f.max_conc[k])) {
        f.max_conc[k] = c;
        f.time_max_conc[k] = t;
      }
      if (std::isnan(f.arrival[k]) && c >= arrival_conc_)
        f.arrival[k] = first ? t : crossing_time(previous_t_, c_before, t, c, arrival_conc_);
    }
  }
}

void SpeciesEnvelopes::write(const std::filesystem::path& dir, const terrain::GeoReference& grid) const {
  std::vector<std::function<void()>> jobs;
  for (std::size_t q = 0; q < fields_.size(); ++q) {
    // By value: the jobs run after the loop.
    const std::string name = names_[q];
    const Fields* f = &fields_[q];
    const double threshold = arrival_conc_;
    jobs.emplace_back([&dir, &grid, name, f] {
      write_field(dir, "max_concentration_" + name, grid, f->max_conc, {"maximum " + name + " concentration", "kg m-3"},
                  ColourRamp::kConcentration);
    });
    jobs.emplace_back([&dir, &grid, name, f] {
      write_field(dir, "time_of_max_concentration_" + name, grid, f->time_max_conc,
                  {"time of the maximum " + name + " concentration", "s"}, ColourRamp::kTime);
    });
    jobs.emplace_back([&dir, &grid, name, f, threshold] {
      write_field(dir, "arrival_time_" + name, grid, f->arrival,
                  {name + " arrival time (C >= " + text::format_number(threshold, 6) + " kg m-3)", "s"},
                  ColourRamp::kTime);
    });
  }
  run_jobs(jobs);
}

void SpeciesEnvelopes::save(StateRecord& r) const {
  for (std::size_t q = 0; q < fields_.size(); ++q) {
    const std::string prefix = "envelopes/species/" + names_[q] + "/";
    r.arrays[prefix + "max_conc"] = fields_[q].max_conc;
    r.arrays[prefix + "time_max_conc"] = fields_[q].time_max_conc;
    r.arrays[prefix + "arrival"] = fields_[q].arrival;
    r.arrays[prefix + "seen_conc"] = fields_[q].seen_conc;
  }
  if (fields_.empty()) return;
  r.arrays["envelopes/species/seen_t"] = seen_t_;
  r.scalars["envelopes/species/previous_t"] = previous_t_;
  r.scalars["envelopes/species/current_t"] = current_t_;
}

void SpeciesEnvelopes::restore(const StateRecord& r) {
  for (std::size_t q = 0; q < fields_.size(); ++q) {
    const std::string prefix = "envelopes/species/" + names_[q] + "/";
    const std::size_t cells = fields_[q].max_conc.size();
    fields_[q].max_conc = r.array(prefix + "max_conc", cells);
    fields_[q].time_max_conc = r.array(prefix + "time_max_conc", cells);
    fields_[q].arrival = r.array(prefix + "arrival", cells);
    fields_[q].seen_conc = r.array(prefix + "seen_conc", cells);
  }
  if (!fields_.empty()) {
    seen_t_ = r.array("envelopes/species/seen_t", seen_t_.size());
    previous_t_ = r.scalar("envelopes/species/previous_t");
    current_t_ = r.scalar("envelopes/species/current_t");
  }
}

}  // namespace sphflood::io
