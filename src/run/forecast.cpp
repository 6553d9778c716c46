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
  r.scalars["run/envelope_travel"] = cadence_.accumulated();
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
  cadence_.restore(r.scalar("run/envelope_travel"));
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
    observe(0.0, 0.0, true);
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
        observe(sim_->time(), sim_->last_dt(), sim_->time() >= t_out);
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
