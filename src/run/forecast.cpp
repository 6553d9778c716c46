// The forecasting run: everything `sphflood run` does between parsing the flags and exiting.
#include "sphflood/run/forecast.hpp"

#include "forecast_inputs.hpp"
#include "forecast_session.hpp"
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
#include "sphflood/io/envelope_cadence.hpp"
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

std::atomic<bool> g_interrupt{false};


}  // namespace

namespace detail {

io::ParticleFields Forecast::fields() const {
  const auto& p = sim_->particles();
  const std::size_t n = sim_->fluid_count();
  const auto s = [n](const std::vector<double>& v) { return std::span<const double>(v.data(), n); };
  io::ParticleFields f{s(p.x), s(p.y), s(p.mass), s(p.rho), s(p.h), s(p.h0), s(p.u_full), s(p.v_full), s(p.conc), s(p.bed)};
  for (const auto& c : p.species_conc) f.species.push_back(s(c));
  return f;
}

// After every step: gauge maxima and the extremes of C. On the output grid (envelopes, hazard,
// receptors) once the fastest signal has travelled output.envelope_travel of a support since
// the last sample, and whenever `force` (t = 0 and the output times): a field smoothed over 2 h0
// changes little in less, and a step's own travel is up to a fifth of a support (CFL 0.2).
void Forecast::observe(double t, double dt, bool force) {
  const swe::PhaseTimer timer(phases_.observers);
  const auto f = fields();
  if (cadence_.due(f, t, dt, force)) {
    envelopes_->begin(t);
    species_envelopes_->begin(t);
    // The envelopes fold in each strip of the grid as soon as it is sampled, in the same team.
    grid_->sample(
        f,
        [&](std::span<const std::size_t> cells) {
          envelopes_->update(*grid_, cells, t);
          hazard_->update(*grid_, cells);
          if (!species_envelopes_->empty()) species_envelopes_->update(*grid_, cells, t);
        },
        io::GridSampler::Fields::kEnvelopes);
    receptors_->track(*grid_, f, t);
  }
  gauges_->track(f, t);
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
  if (in_.threads > 0) omp_set_num_threads(in_.threads);
  make_observers();
  double observers_before = 0.0, outputs_before = 0.0;
  open_netcdf(resume);
  if (resume) {
    restore();
    observers_before = phases_.observers;
    outputs_before = phases_.outputs;
    log::info("resuming at t = " + format_number(sim_->time(), 8) + " s (step " + std::to_string(sim_->steps()) + ")");
  } else {
    start_fresh();
  }
  // Set-up: this session up to here, less the first observation and outputs (timed apart).
  phases_.setup += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count() -
                   (phases_.observers - observers_before) - (phases_.outputs - outputs_before);
  write_summary("running", "");

  Progress progress(in_.duration, rq_.progress);
  try {
    while (sim_->time() < in_.duration) {
      const double t_out = std::min(in_.duration, next_output_ * in_.every);
      if (!step_to(t_out, resume, progress)) return stop_interrupted(t_out, progress);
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
  complete();
  return 0;
}

// The output grid's bed and the observers that sample the run: envelopes, gauges, hazard and
// the species' envelopes.
void Forecast::make_observers() {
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
}

// A new run: the resolved scene, the particles, and the observation and outputs at t = 0.
void Forecast::start_fresh() {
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
  observe(0.0, 0.0, true);
  write_outputs(0.0);
  next_output_ = 1;
}

// Steps to the output time t_out, observing after every step; false when a signal (or
// run.interrupt_after_s, in a first session) asks the run to stop first.
bool Forecast::step_to(double t_out, bool resume, Progress& progress) {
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
    session_particle_steps_ += stepped;
    dt_min_ = std::min(dt_min_, sim_->last_dt());
    dt_max_ = std::max(dt_max_, sim_->last_dt());
    observe(sim_->time(), sim_->last_dt(), sim_->time() >= t_out);
    progress.update(sim_->time(), sim_->steps(), session_particle_steps_);
    const bool stop = g_interrupt.load() || (in_.interrupt_after > 0.0 && sim_->time() >= in_.interrupt_after && !resume);
    if (stop && sim_->time() < in_.duration) return false;
  }
  return true;
}

// An interrupted run: the outputs due, a checkpoint, the results so far and how to resume.
int Forecast::stop_interrupted(double t_out, Progress& progress) {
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

// A completed run: the envelopes, forecast.nc, the snapshots' styles, the QGIS project and the
// summary; the checkpoint is no longer needed.
void Forecast::complete() {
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
}

}  // namespace detail

using detail::Forecast;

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

double output_interval(const scene::Scene& sc) {
  const double every = sc.number("run.output_every_s");
  return every > 0.0 ? every : sc.number("run.duration_s") / 10.0;
}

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
