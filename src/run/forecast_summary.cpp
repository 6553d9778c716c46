// summary.json: the record of the run (inputs, numerics, ledgers) and where its wall time went.
#include "forecast_session.hpp"
#include "output_files.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>

#include "sphflood/core/version.hpp"
#include "sphflood/scene/open_boundaries.hpp"

namespace sphflood::run::detail {

namespace {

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

}  // namespace sphflood::run::detail
