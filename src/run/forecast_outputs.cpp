// What a forecast writes: the snapshots at output times (rasters, quick looks, forecast.nc, particles),
// the envelopes, the restyled series and the QGIS project.
#include "forecast_session.hpp"

#include <functional>

#include "forecast_project.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/parallel_jobs.hpp"
#include "sphflood/io/particle_snapshot.hpp"
#include "sphflood/io/quicklook.hpp"
#include "sphflood/io/receptor_geopackage.hpp"

namespace sphflood::run::detail {

// The colour ramp of a snapshot series: concentration's for C, the depth ramp for depth and speed.
io::ColourRamp series_ramp(const std::string& name) {
  return name.rfind("concentration", 0) == 0 ? io::ColourRamp::kConcentration : io::ColourRamp::kDepth;
}

void Forecast::write_outputs(double t) {
  const swe::PhaseTimer timer(phases_.outputs);
  const std::string tag = time_tag_(t);
  // The step's sample again, with the velocity the rasters need (same particles, same sums).
  grid_->sample(fields(), {}, io::GridSampler::Fields::kWithVelocity);
  const auto& g = *grid_;
  const auto& table = snapshot_fields_;
  std::vector<io::RasterGrid> rasters(table.size());
  for (auto& r : rasters) {
    r.geo = in_.grid;
    r.values.assign(g.size(), io::kNodata);
  }
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.wet(k))
      for (std::size_t f = 0; f < table.size(); ++f) rasters[f].values[k] = static_cast<float>(snapshot_value(table[f], g, k));
  const auto write = [&](const std::string& name, const io::RasterGrid& r, const io::RasterMeta& meta,
                         io::ColourRamp ramp, double lo, double hi) {
    const fs::path path = out_ / (name + "_" + tag + ".tif");
    io::write_geotiff(path, r, meta);
    io::write_qml(path, ramp, lo, hi > lo ? hi : lo + 1.0);
  };
  // The rasters, the quick looks, forecast.nc and the particle snapshot side by side. A
  // concentration's colour range is its largest C so far, a flow field's this snapshot's.
  std::vector<std::function<void()>> jobs;
  for (std::size_t f = 0; f < table.size(); ++f) {
    const SnapshotField& field = table[f];
    if (!field.raster) continue;
    const double top = field.species < 0 ? io::value_range(rasters[f]).second
                       : field.species == 0 ? std::max(c_max_, 1e-12)
                                            : std::max(species_c_max_[static_cast<std::size_t>(field.species) - 1], 1e-12);
    SeriesStyle& style = series_style_[field.name];
    style.ramp = field.ramp;
    style.top = std::max(style.top, top);
    if (in_.write.snapshots)
      jobs.emplace_back([&, f, top] { write(table[f].name, rasters[f], table[f].band, table[f].ramp, 0.0, top); });
    if (in_.write.quicklooks && field.species >= 0)
      jobs.emplace_back([&, f, top] {
        quicklook(out_ / (table[f].name + "_" + tag + ".png"), rasters[f],
                  table[f].legend + " t = " + format_number(t, 8) + " s", table[f].legend, top);
      });
  }
  // forecast.nc and the particle snapshot in one job of their own, beside the GDAL ones: the
  // HDF5 library under both is not built for threads, so they never run side by side.
  jobs.emplace_back([&] {
    // The record's index is the count of outputs before it, which a resumed run restores.
    if (netcdf_) {
      std::vector<std::span<const float>> stack;
      for (const auto& r : rasters) stack.emplace_back(r.values);
      netcdf_->write(outputs_written_.size(), t, stack);
    }
    if (in_.write.particles) write_particles(tag, t);
  });
  run_jobs(jobs);
  gauges_->record(fields(), t);
  outputs_written_.push_back(t);
  const auto rc = sim_->take_refinement_counts();  // splits and merges since the last output
  refine_per_output_.push_back(static_cast<double>(rc.splits));
  refine_per_output_.push_back(static_cast<double>(rc.merges));
}

// particles_<tag>.h5 (+ .xdmf): the fluid particles at time t.
void Forecast::write_particles(const std::string& tag, double t) const {
  const auto& p = sim_->particles();
  const std::size_t n = sim_->fluid_count();
  const auto s = [n](const std::vector<double>& v) { return std::span<const double>(v.data(), n); };
  io::ParticleSnapshot snap;
  snap.time = t;
  snap.origin = in_.dem.geo.origin;
  snap.x = s(p.x);
  snap.y = s(p.y);
  snap.bed = s(p.bed);
  snap.depth = s(p.depth);
  snap.crs_wkt = in_.dem.geo.crs_wkt;
  snap.fields = {{"depth", "m", s(p.depth)},   {"concentration", "kg m-3", s(p.conc)},
                 {"u", "m s-1", s(p.u_full)},  {"v", "m s-1", s(p.v_full)},
                 {"bed", "m", s(p.bed)},       {"mass", "kg", s(p.mass)},
                 {"h", "m", s(p.h)}};
  io::write_particle_snapshot(out_ / ("particles_" + tag + ".h5"), snap);
}

// forecast.nc: a new file, or on --resume the temporary one the interrupted session left.
void Forecast::open_netcdf(bool resume) {
  if (!in_.write.netcdf) return;
  const swe::PhaseTimer timer(phases_.outputs);
  netcdf_.emplace(out_ / "forecast.nc", in_.grid, netcdf_variables(snapshot_fields_),
                  in_.start_s, resume ? io::NetcdfStack::Mode::kAppend : io::NetcdfStack::Mode::kCreate);
}

// Gives forecast.nc its final name: the run completed, or failed after the records it holds.
void Forecast::finish_netcdf() {
  if (!netcdf_) return;
  const swe::PhaseTimer timer(phases_.outputs);
  netcdf_->finish();
  netcdf_.reset();
}

// Concentration over a hillshade, plume only (C below 0.1 % of the colour range is not drawn).
void Forecast::quicklook(const fs::path& png, const io::RasterGrid& field, const std::string& title,
                         const std::string& name, double c_top) const {
  io::QuicklookSpec q;
  q.dem = &in_.dem;
  q.field = &field;
  q.title = title;
  q.field_name = name;
  q.unit = "kg m-3";
  q.ramp = io::ColourRamp::kConcentration;
  q.min = 0.0;
  q.max = c_top;
  q.hide_below = 1e-3 * c_top;
  io::write_quicklook_png(png, q);
}

void Forecast::write_envelopes() {
  const swe::PhaseTimer timer(phases_.outputs);
  envelopes_->write(out_, in_.grid);
  hazard_->write(out_, in_.grid);
  if (in_.write.quicklooks) {
    io::RasterGrid r;
    r.geo = in_.grid;
    r.values.resize(envelopes_->max_conc().size());
    for (std::size_t k = 0; k < r.values.size(); ++k) {
      const double v = envelopes_->max_conc()[k];
      r.values[k] = std::isnan(v) ? io::kNodata : static_cast<float>(v);
    }
    const auto envelope_png = [&](const char* name, const std::vector<double>& v, const std::string& title,
                                  const std::string& legend, const std::string& unit, io::ColourRamp ramp,
                                  std::optional<std::pair<double, double>> range = std::nullopt) {
      io::RasterGrid g;
      g.geo = in_.grid;
      g.values.resize(v.size());
      for (std::size_t k = 0; k < v.size(); ++k) g.values[k] = std::isnan(v[k]) ? io::kNodata : static_cast<float>(v[k]);
      io::QuicklookSpec q;
      q.dem = &in_.dem;
      q.field = &g;
      q.title = title;
      q.field_name = legend;
      q.unit = unit;
      q.ramp = ramp;
      if (range) q.min = range->first, q.max = range->second;
      io::write_quicklook_png(out_ / (std::string(name) + ".png"), q);
    };
    run_jobs({[&] {
                quicklook(out_ / "max_concentration.png", r,
                          "maximum concentration over " + format_number(in_.duration, 8) + " s",
                          "maximum concentration", std::max(c_max_, 1e-12));
              },
              [&] {
                envelope_png("arrival_time", envelopes_->arrival(),
                             "pollutant arrival (C >= " + format_number(in_.arrival_threshold, 4) + " kg m-3)",
                             "arrival time", "s", io::ColourRamp::kTime);
              },
              [&] {
                envelope_png("max_depth", envelopes_->max_depth(),
                             "maximum water depth over " + format_number(in_.duration, 8) + " s", "maximum depth",
                             "m", io::ColourRamp::kDepth);
              },
              [&] {
                envelope_png("max_depth_velocity", hazard_->max_depth_velocity(),
                             "maximum depth x speed over " + format_number(in_.duration, 8) + " s",
                             "maximum depth x speed", "m2 s-1", io::ColourRamp::kConcentration);
              },
              [&] {
                // Classes 1 ... 6 on the ramp's six stops: each class in its palette colour.
                envelope_png("hazard_class", hazard_->worst_class(), "worst hazard class (ARR 2019 H1-H6)",
                             "hazard class", "", io::ColourRamp::kHazard, std::pair(1.0, 6.0));
              }});
  }
  write_species_envelopes();
  if (!receptors_->empty()) {
    receptors_->write_json(out_ / "receptors.json");
    receptors_->write_csv(out_ / "receptors.csv");
    io::write_receptor_geopackage(out_ / "receptors.gpkg", in_.grid.crs_wkt, receptors_->points());
  }
  if (!gauges_->empty()) {
    gauges_->write_csv(out_ / "gauges.csv");
    gauges_->write_geopackage(out_ / "gauges.gpkg", in_.grid.crs_wkt);
  }
}

// The envelopes of species 1, 2, ... and their maximum-concentration quick looks.
void Forecast::write_species_envelopes() {
  if (species_envelopes_->empty()) return;
  species_envelopes_->write(out_, in_.grid);
  if (!in_.write.quicklooks) return;
  std::vector<std::function<void()>> jobs;
  std::vector<io::RasterGrid> grids(species_envelopes_->names().size());
  for (std::size_t q = 0; q < grids.size(); ++q) {
    const auto& v = species_envelopes_->max_conc(q);
    grids[q].geo = in_.grid;
    grids[q].values.resize(v.size());
    for (std::size_t k = 0; k < v.size(); ++k) grids[q].values[k] = std::isnan(v[k]) ? io::kNodata : static_cast<float>(v[k]);
    const std::string name = species_envelopes_->names()[q];
    jobs.emplace_back([&, q, name] {
      quicklook(out_ / ("max_concentration_" + name + ".png"), grids[q],
                "maximum " + name + " concentration over " + format_number(in_.duration, 8) + " s",
                "maximum " + name + " concentration", std::max(species_c_max_[q], 1e-12));
    });
  }
  run_jobs(jobs);
}

// Every snapshot's .qml on its series' common range [0, largest top], so that a colour means
// the same value in every frame the time slider plays (each was written with its own range).
void Forecast::restyle_snapshots() {
  const swe::PhaseTimer timer(phases_.outputs);
  for (const auto& [name, style] : series_style_)
    for (const double t : outputs_written_) {
      const fs::path path = out_ / (name + "_" + time_tag_(t) + ".tif");
      if (fs::exists(path)) io::write_qml(path, style.ramp, 0.0, style.top > 0.0 ? style.top : 1.0);
    }
}

// A run that stops early (interrupted, or a numerical failure) keeps what it computed: the
// envelopes up to its last good step, the snapshots on one range, and forecast.qgz titled with
// `note`. A completed or resumed run writes them again at its end.
void Forecast::write_results_so_far(const std::string& note) {
  write_envelopes();
  restyle_snapshots();
  write_project(note);
}

// forecast.qgz with dem.tif (output.qgis_project), once every file the project shows is written;
// `note` (empty for a completed run) goes into the project's title.
void Forecast::write_project(const std::string& note) {
  if (!in_.write.qgis_project) return;
  const swe::PhaseTimer timer(phases_.outputs);
  // Without snapshot rasters (output.snapshots = false) the project has no time series to show.
  const std::vector<double> series = in_.write.snapshots ? outputs_written_ : std::vector<double>{};
  detail::write_forecast_project(out_, {&in_.dem, in_.grid, &envelopes_->max_depth(), series, time_tag_,
                                        in_.every, in_.start_s, !gauges_->empty(), !receptors_->empty(),
                                        species_envelopes_->names(), note});
}

}  // namespace sphflood::run::detail
