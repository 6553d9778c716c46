// The forecasting run: everything `sphflood run` does between parsing the flags and exiting.
#include "sphflood/run/forecast.hpp"

#include "forecast_inputs.hpp"
#include "forecast_project.hpp"
#include "output_files.hpp"

#include <omp.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "sphflood/boundaries/dem_walls.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/parallel_jobs.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/core/utc_time.hpp"
#include "sphflood/core/version.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/io/depth_reader.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/io/dem_reader.hpp"
#include "sphflood/io/envelopes.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/io/hazard.hpp"
#include "sphflood/io/receptor_geopackage.hpp"
#include "sphflood/io/netcdf_stack.hpp"
#include "sphflood/io/species_envelopes.hpp"
#include "sphflood/io/particle_snapshot.hpp"
#include "sphflood/io/quicklook.hpp"
#include "sphflood/io/time_tag.hpp"
#include "sphflood/io/raster_writer.hpp"
#include "sphflood/io/source_mask.hpp"
#include "sphflood/io/state_file.hpp"
#include "sphflood/run/gauges.hpp"
#include "sphflood/run/progress.hpp"
#include "sphflood/run/receptors.hpp"
#include "sphflood/scene/open_boundaries.hpp"
#include "sphflood/scene/pollutants.hpp"
#include "sphflood/scene/refine_zones.hpp"
#include "sphflood/scene/solver_settings.hpp"
#include "sphflood/setup/depression.hpp"
#include "sphflood/setup/initial_water.hpp"
#include "sphflood/setup/memory_estimate.hpp"
#include "sphflood/setup/seeding.hpp"

namespace sphflood::run {
namespace fs = std::filesystem;
using text::format_number;

namespace {

using detail::Inputs;
using detail::inside_valid_cell;
using detail::load_inputs;
using detail::prepare_output_dir;
using detail::write_text_atomic;

std::atomic<bool> g_interrupt{false};

// summary.json's "species": per [[pollutant]], its decay and its mass ledger (kg), which closes
// with the decayed and produced terms: initial + injected + spilled + boundary in + produced +
// guard = in domain + removed + boundary out + decayed.
nlohmann::json species_json(const integrate::Simulation& sim) {
  nlohmann::json all = nlohmann::json::array();
  const auto& species = sim.species();
  for (std::size_t k = 0; k < species.size(); ++k) {
    const auto& sp = species[k];
    const auto b = sim.pollutant_balance(k);
    all.push_back({{"name", sp.name},
                   {"unit", sp.unit},
                   {"decay_rate_s", sp.decay_rate},
                   {"daughter", sp.daughter >= 0 ? species[static_cast<std::size_t>(sp.daughter)].name : ""},
                   {"yield", sp.yield},
                   {"mass_kg",
                    {{"initial", b.initial},
                     {"injected", b.injected},
                     {"spilled", b.spilled},
                     {"boundary_in", b.boundary_in},
                     {"produced_kg", b.produced},
                     {"in_domain", b.in_domain},
                     {"removed", b.removed},
                     {"boundary_out", b.boundary_out},
                     {"decayed_kg", b.decayed},
                     {"implicit_guard", b.guard},
                     {"relative_residual", b.relative_residual()}}}});
  }
  return all;
}


// ---------------------------------------------------------------------------------------------
// The run itself.
class Forecast {
 public:
  Forecast(const ForecastRequest& rq, scene::Scene sc, fs::path out, fs::path scene_file)
      : rq_(rq),
        sc_(std::move(sc)),
        out_(std::move(out)),
        in_(load_inputs(sc_, scene_file, rq)),
        time_tag_(in_.every, in_.duration) {
    // Placed here, with the inputs, so that a receptor off the DEM stops the run before anything is written.
    std::vector<std::string> species;
    for (const auto& sp : in_.config.species) species.push_back(sp.name);
    receptors_.emplace(in_.receptor_specs, in_.dem, in_.grid, *in_.sampler, in_.dry_depth, species);
  }

  int run(bool resume);

 private:
  io::ParticleFields fields() const;
  void observe(double t);
  void keep_last_good();
  std::string write_last_good() const;
  void open_netcdf(bool resume);
  void finish_netcdf();
  void write_outputs(double t);
  void write_particles(const std::string& tag, double t) const;
  void write_envelopes();
  void restyle_snapshots();
  void write_results_so_far(const std::string& note);
  void write_species_envelopes();
  // The first species' name in band descriptions: "pollutant" unless a [[pollutant]] names it.
  std::string pollutant_label() const {
    return in_.config.species.empty() ? std::string("pollutant") : in_.config.species.front().name;
  }
  void write_project(const std::string& note);
  void quicklook(const fs::path& png, const io::RasterGrid& field, const std::string& title,
                 const std::string& name, double c_top) const;
  void write_summary(const std::string& status, const std::string& reason);
  integrate::PhaseTimes solver_phases() const;
  double wall_seconds() const;
  void checkpoint();
  void restore();
  nlohmann::json record() const;

  const ForecastRequest& rq_;
  scene::Scene sc_;
  fs::path out_;
  // Set before the inputs are read: the run's wall time and its set-up phase start here.
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  Inputs in_;
  io::TimeTag time_tag_;  // the t000400 / t000001.500 part of the per-output file names
  std::optional<integrate::Simulation> sim_;
  // The particles after the last step that passed the stability watch, written as
  // last_good_particles.h5 when a later step fails (copied every step: nine arrays, reusing
  // their capacity).
  struct LastGood {
    double t = -1.0;
    std::vector<double> x, y, bed, depth, conc, u, v, mass, h;
  } last_good_;
  std::optional<io::GridSampler> grid_;
  std::optional<io::Envelopes> envelopes_;
  std::optional<io::SpeciesEnvelopes> species_envelopes_;  // species 1, 2, ... (none for one pollutant)
  std::vector<double> species_c_max_;                      // their largest C so far (legends)
  std::optional<GaugeRecorder> gauges_;
  std::optional<io::HazardEnvelopes> hazard_;
  std::optional<ReceptorMonitor> receptors_;
  std::optional<io::NetcdfStack> netcdf_;  // forecast.nc, a record per output time (output.netcdf)
  std::vector<double> outputs_written_;
  // Per snapshot series (concentration, depth, speed): its colour ramp and the largest top of
  // its snapshots' ranges, so that every frame of the series is styled on one range at the end.
  struct SeriesStyle {
    io::ColourRamp ramp = io::ColourRamp::kDepth;
    double top = 0.0;
  };
  std::map<std::string, SeriesStyle> series_style_;
  std::vector<double> refine_per_output_;  // splits, merges per output interval (pairs)
  long next_output_ = 0;  // index k of the next output time k * every
  double wall_before_ = 0.0;  // s spent in earlier sessions of a resumed run
  double dt_min_ = std::numeric_limits<double>::infinity(), dt_max_ = 0.0;
  double c_min_ = std::numeric_limits<double>::infinity(), c_max_ = 0.0;
  std::size_t initial_particles_ = 0;
  double initial_water_ = 0.0;
  // Wall seconds per phase, earlier sessions of a resumed run included; the solver's own phases
  // of earlier sessions are in solver_before_ (this session's are the Simulation's timers).
  struct Phases {
    double setup = 0.0, solver = 0.0, observers = 0.0, outputs = 0.0, checkpoint = 0.0;
  } phases_;
  integrate::PhaseTimes solver_before_;
  double particle_steps_ = 0.0;  // sum over the steps of the fluid particles stepped
};

io::ParticleFields Forecast::fields() const {
  const auto& p = sim_->particles();
  const std::size_t n = sim_->fluid_count();
  const auto s = [n](const std::vector<double>& v) { return std::span<const double>(v.data(), n); };
  io::ParticleFields f{s(p.x), s(p.y), s(p.mass), s(p.rho), s(p.h), s(p.h0), s(p.u_full), s(p.v_full), s(p.conc), s(p.bed)};
  for (const auto& c : p.species_conc) f.species.push_back(s(c));
  return f;
}

// The colour ramp of a snapshot series: concentration's for C, the depth ramp for depth and speed.
io::ColourRamp series_ramp(const std::string& name) {
  return name.rfind("concentration", 0) == 0 ? io::ColourRamp::kConcentration : io::ColourRamp::kDepth;
}

// Every step: envelopes and hazard on the output grid, gauge maxima, receptors, extremes of C.
void Forecast::observe(double t) {
  const swe::PhaseTimer timer(phases_.observers);
  const auto f = fields();
  // The envelopes fold in each strip of the grid as soon as it is sampled, in the same team.
  grid_->sample(
      f,
      [&](std::span<const std::size_t> cells) {
        envelopes_->update(*grid_, cells, t);
        hazard_->update(*grid_, cells);
        if (!species_envelopes_->empty()) species_envelopes_->update(*grid_, cells, t);
      },
      io::GridSampler::Fields::kEnvelopes);
  gauges_->track(f, t);
  receptors_->track(*grid_, f, t);
  // min and max are exact, so the reduction gives the same extremes for any thread count.
  double c_min = c_min_, c_max = c_max_;
  const auto n = static_cast<std::ptrdiff_t>(f.conc.size());
#pragma omp parallel for schedule(static) reduction(min : c_min) reduction(max : c_max) if (f.conc.size() > swe::kParallelMin)
  for (std::ptrdiff_t i = 0; i < n; ++i) c_min = std::min(c_min, f.conc[i]), c_max = std::max(c_max, f.conc[i]);
  c_min_ = c_min;
  c_max_ = c_max;
  for (std::size_t q = 0; q < f.species.size(); ++q)
    for (const double c : f.species[q]) species_c_max_[q] = std::max(species_c_max_[q], c);
}

void Forecast::write_outputs(double t) {
  const swe::PhaseTimer timer(phases_.outputs);
  const std::string tag = time_tag_(t);
  // The step's sample again, with the velocity the rasters need (same particles, same sums).
  grid_->sample(fields(), {}, io::GridSampler::Fields::kWithVelocity);
  const auto& g = *grid_;
  io::RasterGrid depth, speed, u, v, conc;
  depth.geo = speed.geo = u.geo = v.geo = conc.geo = in_.grid;
  depth.values.assign(g.size(), io::kNodata);
  speed.values = u.values = v.values = conc.values = depth.values;
  for (std::size_t k = 0; k < g.size(); ++k)
    if (g.wet(k)) {
      depth.values[k] = static_cast<float>(g.depth(k));
      speed.values[k] = static_cast<float>(g.speed(k));
      u.values[k] = static_cast<float>(g.u(k));
      v.values[k] = static_cast<float>(g.v(k));
      conc.values[k] = static_cast<float>(g.conc(k));
    }
  const auto write = [&](const std::string& name, const io::RasterGrid& r, const io::RasterMeta& meta,
                         io::ColourRamp ramp, double lo, double hi) {
    const fs::path path = out_ / (name + "_" + tag + ".tif");
    io::write_geotiff(path, r, meta);
    io::write_qml(path, ramp, lo, hi > lo ? hi : lo + 1.0);
  };
  const double c_top = std::max(c_max_, 1e-12);
  // The rasters and the quick look with GDAL side by side; then forecast.nc and the particle
  // snapshot on this thread (the HDF5 library under both is not built for threads).
  const auto depth_top = io::value_range(depth).second, speed_top = io::value_range(speed).second;
  for (const auto& [name, top] : {std::pair{"concentration", c_top}, {"depth", depth_top}, {"speed", speed_top}}) {
    SeriesStyle& style = series_style_[name];
    style.ramp = series_ramp(name);
    style.top = std::max(style.top, top);
  }
  const bool particles = sc_.boolean("output.particles");
  std::vector<std::function<void()>> jobs;
  if (sc_.boolean("output.snapshots"))
    jobs = {
      [&] {
        write("concentration", conc, {pollutant_label() + " concentration", "kg m-3"}, io::ColourRamp::kConcentration,
              0.0, c_top);
      },
      [&] { write("depth", depth, {"water depth", "m"}, io::ColourRamp::kDepth, 0.0, depth_top); },
      [&] { write("speed", speed, {"flow speed", "m s-1"}, io::ColourRamp::kDepth, 0.0, speed_top); }};
  if (sc_.boolean("output.quicklooks"))
    jobs.emplace_back([&] {
      quicklook(out_ / ("concentration_" + tag + ".png"), conc, "concentration t = " + format_number(t, 8) + " s",
                "concentration", c_top);
    });
  // Species 1, 2, ...: their own snapshots and quick looks, the species name in file and band.
  std::vector<io::RasterGrid> more(g.species_count());
  for (std::size_t q = 0; q < more.size(); ++q) {
    more[q].geo = in_.grid;
    more[q].values.assign(g.size(), io::kNodata);
    for (std::size_t k = 0; k < g.size(); ++k)
      if (g.wet(k)) more[q].values[k] = static_cast<float>(g.species_conc(q, k));
    const std::string name = in_.config.species[q + 1].name;
    const double top = std::max(species_c_max_[q], 1e-12);
    SeriesStyle& style = series_style_["concentration_" + name];
    style.ramp = io::ColourRamp::kConcentration;
    style.top = std::max(style.top, top);
    if (sc_.boolean("output.snapshots"))
      jobs.emplace_back([&, q, name, top] {
        write("concentration_" + name, more[q], {name + " concentration", "kg m-3"}, io::ColourRamp::kConcentration,
              0.0, top);
      });
    if (sc_.boolean("output.quicklooks"))
      jobs.emplace_back([&, q, name, top] {
        quicklook(out_ / ("concentration_" + name + "_" + tag + ".png"), more[q],
                  name + " concentration t = " + format_number(t, 8) + " s", name + " concentration", top);
      });
  }
  run_jobs(jobs);
  // The record's index is the count of outputs before it, which a resumed run restores.
  if (netcdf_) {
    std::vector<std::span<const float>> stack = {depth.values, speed.values, u.values, v.values, conc.values};
    for (const auto& m : more) stack.emplace_back(m.values);
    netcdf_->write(outputs_written_.size(), t, stack);
  }
  if (particles) write_particles(tag, t);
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

// The fields of forecast.nc, in the order write_outputs hands them over.
// The fields of forecast.nc: the flow, the first species as `concentration`, and each further
// species as `concentration_<name>`.
std::vector<io::StackVariable> netcdf_variables(const std::vector<transport::Species>& species) {
  std::vector<io::StackVariable> v = {
      {"depth", "water depth", "m", ""},
      {"speed", "flow speed", "m s-1", ""},
      {"u", "flow velocity along x (grid east)", "m s-1", ""},
      {"v", "flow velocity along y (grid north)", "m s-1", ""},
      {"concentration", "pollutant concentration (mass per volume of water)", "kg m-3", ""}};
  for (std::size_t q = 1; q < species.size(); ++q)
    v.push_back({"concentration_" + species[q].name, species[q].name + " concentration (mass per volume of water)",
                 "kg m-3", ""});
  return v;
}

// forecast.nc: a new file, or on --resume the temporary one the interrupted session left.
void Forecast::open_netcdf(bool resume) {
  if (!sc_.boolean("output.netcdf")) return;
  const swe::PhaseTimer timer(phases_.outputs);
  netcdf_.emplace(out_ / "forecast.nc", in_.grid, netcdf_variables(in_.config.species),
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
  if (sc_.boolean("output.quicklooks")) {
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
  if (!sc_.boolean("output.quicklooks")) return;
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
  if (!sc_.boolean("output.qgis_project")) return;
  const swe::PhaseTimer timer(phases_.outputs);
  // Without snapshot rasters (output.snapshots = false) the project has no time series to show.
  const std::vector<double> series = sc_.boolean("output.snapshots") ? outputs_written_ : std::vector<double>{};
  detail::write_forecast_project(out_, {&in_.dem, in_.grid, &envelopes_->max_depth(), series, time_tag_,
                                        in_.every, in_.start_s, !gauges_->empty(), !receptors_->empty(),
                                        species_envelopes_->names(), note});
}

nlohmann::json Forecast::record() const {
  nlohmann::json j;
  j["sphflood_version"] = kVersion;
  j["dem"] = in_.dem.source;
  j["crs"] = in_.dem.geo.crs_name;
  j["epsg"] = in_.dem.geo.epsg ? nlohmann::json(*in_.dem.geo.epsg) : nlohmann::json(nullptr);
  j["initial_water"] = {{"source", in_.water_source},
                        {"method", in_.water_method},
                        {"particles", in_.seed.count},
                        {"spacing_m", in_.spacing},
                        {"grid_volume_m3", in_.seed.grid_volume_m3},
                        {"particle_volume_m3", in_.seed.particle_volume_m3}};
  if (in_.depression) {
    const auto& d = *in_.depression;
    j["initial_water"]["depression"] = {{"level_m", d.depression.pour_level},
                                        {"pour_point", {d.pour_map.x(), d.pour_map.y()}},
                                        {"seed", {in_.depression_seed.x(), in_.depression_seed.y()}},
                                        {"volume_m3", d.fill.volume_m3},
                                        {"wet_cells", d.fill.wet_cells}};
  }
  nlohmann::json sources = nlohmann::json::array();
  for (const auto& s : in_.source_specs) {
    nlohmann::json e{{"name", s.name}, {"origin", s.origin}, {"continuous", s.continuous}};
    if (s.shape == scene::SourceShape::kDisc) e["disc"] = {s.centre.x(), s.centre.y(), s.radius};
    if (s.continuous) e["rate_kg_s"] = s.rate; else e["c0_kg_m3"] = s.c0;
    if (s.spill_volume > 0.0) e["spill_volume_m3"] = s.spill_volume;
    if (s.spill_rate > 0.0) e["spill_rate_m3_s"] = s.spill_rate, e["spill_duration_s"] = s.spill_duration;
    sources.push_back(e);
  }
  j["sources"] = sources;
  nlohmann::json keys;
  for (const auto& spec : scene::schema()) keys[spec.key] = {{"value", sc_.string(spec.key)}, {"from", sc_.origin(spec.key)}};
  j["scene"] = keys;
  j["duration_s"] = in_.duration;
  j["output_every_s"] = in_.every;
  if (receptors_ && !receptors_->empty()) j["receptors"] = receptors_->results();
  j["thresholds"] = {{"arrival_concentration_kg_m3", in_.arrival_threshold},
                     {"flood_depth_m", in_.depth_threshold},
                     {"dry_depth_m", in_.dry_depth}};
  const auto& cfg = in_.config;
  j["numerics"] = {{"cfl", cfg.cfl},
                   {"diffusivity_model", sc_.string("transport.model")},
                   {"diffusion_operator", sc_.string("transport.operator")},
                   {"diffusion_stepping", sc_.string("transport.stepping")},
                   {"bed_operator", sc_.string("bed.operator")},
                   {"stabilisation", sc_.string("swe.stabilisation")},
                   {"pressure", sc_.string("swe.pressure")},
                   {"threads", omp_get_max_threads()}};
  // The closed-domain energy-head bound of the stability watch and how near the run came to it.
  if (sim_ && std::isfinite(sim_->head_bound().head)) {
    const auto& b = sim_->head_bound();
    const double e = sim_->largest_head_excess();
    j["numerics"]["energy_head"] = {{"initial_head_m", b.head},
                                    {"allowance_m", b.slack},
                                    {"largest_excess_m", std::isfinite(e) ? nlohmann::json(e) : nlohmann::json()}};
  }
  return j;
}

void Forecast::write_summary(const std::string& status, const std::string& reason) {
  nlohmann::json j = record();
  j["status"] = status;
  if (!reason.empty()) j["reason"] = reason;
  const double wall = wall_seconds();
  j["wall_time_s"] = wall;
  // Where the wall time went; "other" is the rest (summaries, the progress line, clean-up).
  const integrate::PhaseTimes solver = solver_phases();
  const double known = phases_.setup + phases_.solver + phases_.observers + phases_.outputs + phases_.checkpoint;
  j["wall_time_by_phase_s"] = {{"setup", phases_.setup},
                               {"solver", phases_.solver},
                               {"solver_phases", {{"neighbours", solver.neighbours},
                                                  {"density", solver.density},
                                                  {"forces", solver.forces},
                                                  {"transport", solver.transport},
                                                  {"bookkeeping", solver.bookkeeping}}},
                               {"observers", phases_.observers},
                               {"outputs", phases_.outputs},
                               {"checkpoint", phases_.checkpoint},
                               {"other", std::max(0.0, wall - known)}};
  j["particle_steps"] = particle_steps_;
  j["particle_steps_per_s"] = wall > 0.0 ? particle_steps_ / wall : 0.0;
  if (sim_) {
    const auto& s = *sim_;
    const auto b = s.pollutant_balance();
    const auto& tt = s.transport_totals();
    j["simulated_time_s"] = s.time();
    j["steps"] = s.steps();
    j["particles"] = {{"initial", initial_particles_}, {"final", s.fluid_count()}, {"removed", s.removals().count()}};
    j["time_step_s"] = {{"min", std::isfinite(dt_min_) ? dt_min_ : 0.0},
                        {"max", dt_max_},
                        {"mean", s.steps() > 0 ? s.time() / static_cast<double>(s.steps()) : 0.0}};
    // Water balance: initial + in through open boundaries and spills = final + removed + out.
    double water_in = 0.0, water_out = 0.0;
    nlohmann::json open = nlohmann::json::array();
    for (const auto& z : s.open_boundaries()) {
      const auto& l = z.ledger();
      water_in += l.volume_in * kWaterDensity;
      water_out += l.volume_out * kWaterDensity;
      open.push_back({{"name", z.boundary().name},
                      {"kind", boundaries::to_string(z.boundary().kind)},
                      {"volume_in_m3", l.volume_in},
                      {"volume_out_m3", l.volume_out},
                      {"line_volume_m3", l.line_volume},
                      {"pollutant_in_kg", l.pollutant_in},
                      {"pollutant_out_kg", l.pollutant_out},
                      {"particles_in", l.particles_in},
                      {"particles_out", l.particles_out},
                      {"subcritical_updates", l.subcritical_updates},
                      {"supercritical_updates", l.supercritical_updates},
                      {"last_regime", boundaries::to_string(l.regime)},
                      {"last_froude", l.froude}});
    }
    if (!open.empty()) j["open_boundaries"] = open;
    nlohmann::json spills = nlohmann::json::array();
    for (const auto& spill : s.spills()) {
      const auto& l = spill.ledger();
      const auto& r = spill.release();
      water_in += l.volume_in * kWaterDensity;
      spills.push_back({{"name", r.name},
                        {"kind", r.is_rate() ? "rate" : "volume"},
                        {"volume_m3", r.total()},
                        {"start_s", r.start},
                        {"end_s", r.end()},
                        {"c0_kg_m3", r.c0},
                        {"volume_in_m3", l.volume_in},
                        {"pollutant_in_kg", l.pollutant_in},
                        {"particles_in", l.particles_in},
                        {"grown_volume_m3", l.grown_volume},
                        {"lattice_points", spill.slot_count()},
                        {"reference_depth_m", spill.reference_depth()}});
    }
    if (!spills.empty()) j["spills"] = spills;
    const double scale = std::max(initial_water_ + water_in, 1e-300);
    j["water_mass_kg"] = {{"initial", initial_water_},
                          {"final", s.water_mass()},
                          {"removed", s.removals().mass},
                          {"in", water_in},
                          {"out", water_out},
                          {"relative_residual",
                           (s.water_mass() + s.removals().mass + water_out - initial_water_ - water_in) / scale}};
    j["pollutant_mass_kg"] = {{"initial", b.initial},     {"injected", b.injected},  {"spilled", b.spilled},
                              {"not_injected", b.not_injected}, {"in_domain", b.in_domain},
                              {"removed", b.removed},     {"implicit_guard", b.guard},
                              {"relative_residual", b.relative_residual()}};
    if (!in_.config.species.empty()) {
      // The first species' decay and ingrowth close its ledger above; a run without species has none.
      j["pollutant_mass_kg"]["decayed_kg"] = b.decayed;
      j["pollutant_mass_kg"]["produced_kg"] = b.produced;
      j["species"] = species_json(s);
    }
    j["concentration_kg_m3"] = {{"min", std::isfinite(c_min_) ? c_min_ : 0.0}, {"max", c_max_}};
    j["diffusion"] = {{"flow_steps_with_diffusion", tt.calls},   {"explicit_substeps", tt.explicit_substeps},
                      {"max_substeps_per_step", tt.max_substeps}, {"implicit_steps", tt.implicit_steps},
                      {"cg_iterations", tt.cg_iterations},        {"tensor_steps", tt.tensor_steps}};
    j["outputs_s"] = outputs_written_;
    if (in_.config.refinement.enabled) {
      nlohmann::json per = nlohmann::json::array();
      for (std::size_t k = 0; k + 1 < refine_per_output_.size(); k += 2)
        per.push_back({{"t_s", outputs_written_.at(k / 2)}, {"splits", refine_per_output_[k]}, {"merges", refine_per_output_[k + 1]}});
      j["refinement"] = {{"splits", s.refinement_totals().splits}, {"merges", s.refinement_totals().merges},
                         {"refused_at_max_particles", s.refinement_totals().refused},
                         {"vertices_joined", s.refinement_totals().joined}, {"per_output", per}};
    }
  }
  write_text_atomic(out_ / "summary.json", j.dump(2) + "\n");
}

// Wall seconds of the run so far, earlier sessions of a resumed run included.
double Forecast::wall_seconds() const {
  return wall_before_ + std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Forecast::checkpoint() {
  const swe::PhaseTimer timer(phases_.checkpoint);
  StateRecord r;
  sim_->save(r);
  envelopes_->save(r);
  species_envelopes_->save(r);
  if (!species_c_max_.empty()) r.arrays["run/species_c_max"] = species_c_max_;
  hazard_->save(r);
  gauges_->save(r);
  receptors_->save(r);
  r.integers["run/next_output"] = {next_output_};
  r.arrays["run/outputs_written"] = outputs_written_;
  r.arrays["run/refine_per_output"] = refine_per_output_;
  r.scalars["run/wall_s"] = wall_seconds();
  r.scalars["run/dt_min"] = dt_min_;
  r.scalars["run/dt_max"] = dt_max_;
  r.scalars["run/c_min"] = c_min_;
  r.scalars["run/c_max"] = c_max_;
  for (const auto& [name, style] : series_style_) r.scalars["run/series_top/" + name] = style.top;
  r.scalars["run/initial_water"] = initial_water_;
  r.integers["run/initial_particles"] = {static_cast<std::int64_t>(initial_particles_)};
  const integrate::PhaseTimes solver = solver_phases();
  r.arrays["run/phase_s"] = {phases_.setup,      phases_.solver,  phases_.observers, phases_.outputs,
                             phases_.checkpoint, solver.neighbours, solver.density,  solver.forces,
                             solver.transport,   solver.bookkeeping, particle_steps_};
  r.texts["run/version"] = kVersion;
  io::write_state(out_ / "checkpoint.h5", r);
}

void Forecast::restore() {
  const StateRecord r = io::read_state(out_ / "checkpoint.h5");
  sim_.emplace(integrate::Simulation::restore(r, in_.config, &*in_.sampler));
  envelopes_->restore(r);
  species_envelopes_->restore(r);
  if (!species_c_max_.empty()) species_c_max_ = r.array("run/species_c_max", species_c_max_.size());
  hazard_->restore(r);
  gauges_->restore(r);
  receptors_->restore(r);
  next_output_ = r.integer("run/next_output");
  outputs_written_ = r.array("run/outputs_written");
  if (r.arrays.count("run/refine_per_output")) refine_per_output_ = r.array("run/refine_per_output");
  wall_before_ = r.scalar("run/wall_s");
  dt_min_ = r.scalar("run/dt_min");
  dt_max_ = r.scalar("run/dt_max");
  c_min_ = r.scalar("run/c_min");
  c_max_ = r.scalar("run/c_max");
  // The snapshot series' ranges so far (absent from checkpoints before 2026-12-25: restyled
  // from the snapshots written after the resume).
  for (const auto& [key, top] : r.scalars)
    if (key.rfind("run/series_top/", 0) == 0) series_style_[key.substr(15)] = {series_ramp(key.substr(15)), top};
  initial_water_ = r.scalar("run/initial_water");
  initial_particles_ = static_cast<std::size_t>(r.integer("run/initial_particles"));
  sim_->reset_phase_times();
  // Checkpoints written before the phases were recorded resume with phases from here on.
  if (const auto it = r.arrays.find("run/phase_s"); it != r.arrays.end() && it->second.size() == 11) {
    const auto& a = it->second;
    phases_ = {a[0], a[1], a[2], a[3], a[4]};
    solver_before_ = {a[5], a[6], a[7], a[8], a[9]};
    particle_steps_ = a[10];
  }
}

// The solver's phases over the whole run: earlier sessions plus the Simulation's timers.
integrate::PhaseTimes Forecast::solver_phases() const {
  integrate::PhaseTimes t = solver_before_;
  if (sim_) {
    const auto now = sim_->phase_times();
    t.neighbours += now.neighbours;
    t.density += now.density;
    t.forces += now.forces;
    t.transport += now.transport;
    t.bookkeeping += now.bookkeeping;
  }
  return t;
}

void Forecast::keep_last_good() {
  const auto& p = sim_->particles();
  const auto n = static_cast<std::ptrdiff_t>(sim_->fluid_count());
  auto& g = last_good_;
  g.t = sim_->time();
  const std::pair<std::vector<double>*, const std::vector<double>*> arrays[] = {
      {&g.x, &p.x},       {&g.y, &p.y},       {&g.bed, &p.bed},   {&g.depth, &p.depth}, {&g.conc, &p.conc},
      {&g.u, &p.u_full},  {&g.v, &p.v_full},  {&g.mass, &p.mass}, {&g.h, &p.h}};
  for (const auto& [to, from] : arrays) to->resize(static_cast<std::size_t>(n));
#pragma omp parallel for schedule(dynamic, 1) if (sim_->fluid_count() > swe::kParallelMin)
  for (int a = 0; a < 9; ++a) std::copy(arrays[a].second->begin(), arrays[a].second->begin() + n, arrays[a].first->begin());
}

// The state before the failing step as a particle snapshot; returns the sentence for the
// diagnosis ("" when there is none).
std::string Forecast::write_last_good() const {
  const auto& g = last_good_;
  if (g.t < 0.0) return "";
  io::ParticleSnapshot snap;
  snap.time = g.t;
  snap.origin = in_.dem.geo.origin;
  snap.x = g.x;
  snap.y = g.y;
  snap.bed = g.bed;
  snap.depth = g.depth;
  snap.crs_wkt = in_.dem.geo.crs_wkt;
  snap.fields = {{"depth", "m", g.depth}, {"concentration", "kg m-3", g.conc}, {"u", "m s-1", g.u},
                 {"v", "m s-1", g.v},     {"bed", "m", g.bed},                {"mass", "kg", g.mass},
                 {"h", "m", g.h}};
  const fs::path file = out_ / "last_good_particles.h5";
  try {
    io::write_particle_snapshot(file, snap);
  } catch (const std::exception& e) {
    return "; the last good state could not be written (" + std::string(e.what()) + ")";
  }
  return "; the last good state (t = " + format_number(g.t, 10) + " s, " + std::to_string(g.x.size()) +
         " particles) is in " + file.string() + " (+ .xdmf for ParaView)";
}

int Forecast::run(bool resume) {
  const int threads = static_cast<int>(sc_.integer("run.threads"));
  if (threads > 0) omp_set_num_threads(threads);
  std::vector<double> bed_at_pixels(static_cast<std::size_t>(in_.grid.width) * in_.grid.height,
                                    std::numeric_limits<double>::quiet_NaN());
  for (int row = 0; row < in_.grid.height; ++row)
    for (int col = 0; col < in_.grid.width; ++col) {
      const Vec2 p = in_.grid.cell_centre_local(col, row);
      if (!inside_valid_cell(in_.dem, p)) continue;
      const auto b = in_.sampler->sample(p);
      if (b.inside()) bed_at_pixels[static_cast<std::size_t>(row) * in_.grid.width + col] = b.elevation;
    }
  grid_.emplace(in_.grid, bed_at_pixels, in_.dry_depth);
  envelopes_.emplace(grid_->size(), std::move(bed_at_pixels),
                     io::EnvelopeThresholds{in_.arrival_threshold, in_.depth_threshold});
  gauges_.emplace(in_.gauges, *in_.sampler, in_.dry_depth, in_.arrival_threshold, in_.depth_threshold);
  hazard_.emplace(grid_->size(), in_.hazard);
  std::vector<std::string> more_species;
  for (std::size_t q = 1; q < in_.config.species.size(); ++q) more_species.push_back(in_.config.species[q].name);
  if (!in_.config.species.empty()) envelopes_->name_pollutant(in_.config.species.front().name);
  species_envelopes_.emplace(grid_->size(), more_species, in_.arrival_threshold);
  gauges_->set_species(more_species);
  species_c_max_.assign(more_species.size(), 0.0);

  double observers_before = 0.0, outputs_before = 0.0;
  open_netcdf(resume);
  if (resume) {
    restore();
    observers_before = phases_.observers;
    outputs_before = phases_.outputs;
    log::info("resuming at t = " + format_number(sim_->time(), 8) + " s (step " + std::to_string(sim_->steps()) + ")");
  } else {
    // The depression fill is recorded as the level fill it made, so the record reruns the case.
    if (in_.depression)
      sc_.set("water.level", format_number(in_.depression->depression.pour_level, 17), "depression fill around the first source");
    // A start time the run chose is recorded, so that --resume and a rerun keep the same time axis.
    if (sc_.string("run.start_time").empty())
      sc_.set("run.start_time", utc::iso8601(in_.start_s * 1000), "the time the run started");
    sc_.write_resolved(out_ / "resolved_scene.toml",
                       std::string("resolved scene written by sphflood ") + kVersion + " (run)");
    // The sources ride along as [[source]] tables so that the record reproduces the run.
    {
      std::ofstream app(out_ / "resolved_scene.toml", std::ios::app);
      app << scene::sources_to_toml(in_.source_specs);
      app << scene::open_boundaries_to_toml(in_.boundary_specs);
      app << scene::refine_zones_to_toml(in_.zone_specs);
      app << scene::receptors_to_toml(in_.receptor_specs);
      app << scene::pollutants_to_toml(in_.pollutant_specs);
    }
    sim_.emplace(std::move(in_.water), in_.config, &*in_.sampler);
    sim_->reset_phase_times();  // the solver's phases count steps; its start-up is set-up
    initial_particles_ = sim_->fluid_count();
    initial_water_ = sim_->water_mass();
    for (const auto& spill : sim_->spills()) initial_water_ -= spill.ledger().volume_in * kWaterDensity;  // counted as in
    log::info("initial water: " + in_.water_source + "; " + std::to_string(initial_particles_) +
              " particles at " + format_number(in_.spacing) + " m");
    observe(0.0);
    write_outputs(0.0);
    next_output_ = 1;
  }
  // Set-up: this session up to here, less the first observation and outputs (timed apart).
  phases_.setup += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() -
                   (phases_.observers - observers_before) - (phases_.outputs - outputs_before);
  write_summary("running", "");

  Progress progress(in_.duration, rq_.progress);
  const double interrupt_after = sc_.number("run.interrupt_after_s");
  double session_particle_steps = 0.0;  // the progress line's rate is this session's
  try {
    while (sim_->time() < in_.duration) {
      const double t_out = std::min(in_.duration, next_output_ * in_.every);
      while (sim_->time() < t_out) {
        {
          const swe::PhaseTimer timer(phases_.observers);
          keep_last_good();
        }
        const double stepped = static_cast<double>(sim_->fluid_count());
        {
          const swe::PhaseTimer timer(phases_.solver);
          sim_->advance_step(t_out);
        }
        particle_steps_ += stepped;
        session_particle_steps += stepped;
        dt_min_ = std::min(dt_min_, sim_->last_dt());
        dt_max_ = std::max(dt_max_, sim_->last_dt());
        observe(sim_->time());
        progress.update(sim_->time(), sim_->steps(), session_particle_steps);
        const bool stop = g_interrupt.load() || (interrupt_after > 0.0 && sim_->time() >= interrupt_after && !resume);
        if (stop && sim_->time() < in_.duration) {
          if (sim_->time() >= t_out) {
            write_outputs(t_out);
            ++next_output_;
          }
          checkpoint();
          netcdf_.reset();  // closed under its temporary name, for --resume to extend
          write_results_so_far("interrupted at t = " + format_number(sim_->time(), 8) + " s");
          write_summary("interrupted", "stopped by a signal after the step to t = " + format_number(sim_->time(), 10) +
                                           " s; continue with --resume " + out_.string());
          progress.finish();
          log::warning("interrupted at t = " + format_number(sim_->time(), 8) + " s; checkpoint written to " +
                       (out_ / "checkpoint.h5").string() + "; continue with: sphflood run --resume " + out_.string());
          return kExitInterrupted;
        }
      }
      write_outputs(t_out);
      ++next_output_;
    }
  } catch (const NumericalError& e) {
    progress.finish();
    const std::string snapshot = write_last_good();
    try {
      finish_netcdf();
      write_results_so_far("failed after t = " + format_number(std::max(last_good_.t, 0.0), 8) + " s");
    } catch (const Error&) {  // the numerical failure is the one to report
    }
    write_summary("failed", std::string(e.what()) + snapshot);
    throw NumericalError(std::string(e.what()) + snapshot);
  } catch (const Error& e) {
    progress.finish();
    try {
      finish_netcdf();
    } catch (const Error&) {  // the first error is the one to report
    }
    write_summary("failed", e.what());
    throw;
  }
  progress.finish();
  write_envelopes();
  finish_netcdf();
  restyle_snapshots();
  write_project("");
  write_summary("completed", "");
  std::error_code ec;
  fs::remove(out_ / "checkpoint.h5", ec);
  log::info("completed " + format_number(in_.duration, 8) + " s in " + std::to_string(sim_->steps()) +
            " steps; outputs in " + out_.string());
  for (const auto& line : receptors_->console_lines()) log::info(line);
  return 0;
}

}  // namespace

void request_interrupt() { g_interrupt.store(true); }

struct SceneSimulation::Parts {
  Inputs in;
  std::optional<integrate::Simulation> sim;
  Parts(const scene::Scene& sc, const fs::path& scene_file) : in(load_inputs(sc, scene_file, {})) {
    sim.emplace(std::move(in.water), in.config, &*in.sampler);
  }
};

SceneSimulation::SceneSimulation(const scene::Scene& scene, const fs::path& scene_file)
    : parts_(std::make_unique<Parts>(scene, scene_file)) {}
SceneSimulation::~SceneSimulation() = default;
integrate::Simulation& SceneSimulation::simulation() { return *parts_->sim; }

int run_forecast(const ForecastRequest& rq) {
  if (!rq.resume.empty()) {
    const fs::path dir = rq.resume;
    if (!fs::exists(dir / "checkpoint.h5"))
      throw InputError("--resume " + dir.string() + ": no checkpoint.h5 there (only an interrupted run can be resumed)");
    scene::Scene sc;
    sc.load_file(dir / "resolved_scene.toml");
    Forecast f(rq, std::move(sc), dir, dir / "resolved_scene.toml");
    return f.run(true);
  }
  const fs::path out = rq.scene.string("output.dir");
  // Every input is read and checked before the output folder is touched.
  Forecast f(rq, rq.scene, out, rq.scene_file);
  prepare_output_dir(out, rq.overwrite);
  return f.run(false);
}

}  // namespace sphflood::run
