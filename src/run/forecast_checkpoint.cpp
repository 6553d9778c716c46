// checkpoint.h5: everything a resumed run needs, each part under its own named keys.
#include "forecast_session.hpp"
#include "output_files.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "sphflood/core/version.hpp"
#include "sphflood/io/state_file.hpp"

namespace sphflood::run::detail {

namespace {

// Every phase's wall seconds under its checkpoint key: written and read through this one list.
std::vector<std::pair<std::string, double*>> phase_keys(Forecast::Phases& run, integrate::PhaseTimes& solver) {
  return {{"run/phase/setup", &run.setup},
          {"run/phase/solver", &run.solver},
          {"run/phase/observers", &run.observers},
          {"run/phase/outputs", &run.outputs},
          {"run/phase/checkpoint", &run.checkpoint},
          {"run/phase/solver_neighbours", &solver.neighbours},
          {"run/phase/solver_density", &solver.density},
          {"run/phase/solver_forces", &solver.forces},
          {"run/phase/solver_transport", &solver.transport},
          {"run/phase/solver_bookkeeping", &solver.bookkeeping}};
}

}  // namespace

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
  integrate::PhaseTimes solver = solver_phases();
  for (const auto& [key, seconds] : phase_keys(phases_, solver)) r.scalars[key] = *seconds;
  r.scalars["run/particle_steps"] = particle_steps_;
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
  // Checkpoints written before the phases were recorded by name resume with phases from here on.
  if (r.scalars.count("run/particle_steps")) {
    for (const auto& [key, seconds] : phase_keys(phases_, solver_before_)) *seconds = r.scalar(key);
    particle_steps_ = r.scalar("run/particle_steps");
  }
}


}  // namespace sphflood::run::detail
