// The time loop: the leapfrog of formulation §5 as a sequence of operators, its start and checkpoint.
#include "sphflood/integrate/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/integrate/leapfrog.hpp"
#include "sphflood/integrate/wall_reflection.hpp"
#include "sphflood/refine/density_fit.hpp"

namespace sphflood::integrate {

namespace {
// The density fit's reach (rings of neighbours round the changed particles) and rounds. Twelve
// rings free the whole of the verify lakes, whose edge defect spreads to the walls (max|u| of
// the zone lake at 1.25 / 1 / 0.5 m: 3 rings 4.8e-3 / 4.6e-4 / 1.3e-2 m/s, 6 rings 4.3e-4 /
// 2.6e-3 / 5.7e-3, 12 rings 5.1e-4 / 6.3e-4 / 2.6e-3).
constexpr int kFitRings = 12;
constexpr int kFitRounds = 4;

// Splitting puts particles of unequal h side by side: the density is then the scatter sum
// [formulation §1.4, §6.1].
swe::SweParameters solver_parameters(const SimulationConfig& config) {
  swe::SweParameters p = config.swe;
  if (config.refinement.enabled) p.scatter_density = true;
  p.keep_within = config.diffusivity.active();  // the diffusion's pairs come from the force pass
  return p;
}

transport::DiffusionSettings diffusion_settings(const SimulationConfig& config) {
  transport::DiffusionSettings s = config.diffusion;
  s.dim = config.swe.dim;
  return s;
}

refine::RefinementSettings refinement_settings(const SimulationConfig& config) {
  refine::RefinementSettings s = config.refinement;
  s.kappa = config.swe.kappa;  // one kappa: the fluid's
  return s;
}

DomainBox domain_box(const SimulationConfig& c) { return {c.x_lo, c.x_hi, c.y_lo, c.y_hi}; }

// The names of species 1, 2, ... (their checkpoint keys); none for one pollutant.
std::vector<std::string> later_species(const SimulationConfig& config) {
  std::vector<std::string> names;
  for (std::size_t s = 1; s < config.species.size(); ++s) names.push_back(config.species[s].name);
  return names;
}

}  // namespace

// The members both constructors share: the solver and the operators, each with its settings.
Simulation::Simulation(SimulationConfig& config, const terrain::BedSampler* bed, const terrain::BedLine* line)
    : config_(config),
      bed_(bed),
      line_(line),
      solver_(solver_parameters(config), config.walls, bed, line),
      open_(config.open_boundaries, config.open_boundary_invariant, config.swe.kappa, config.swe.dim,
            later_species(config)),
      refinement_(refinement_settings(config), config.swe.dim,
                  {config.walls, domain_box(config), config.virtual_walls, &open_.zones(), config.periodic}),
      spills_(std::move(config.spills)),
      removal_(domain_box(config), config.swe.h_removal_factor, config.swe.dim, later_species(config)),
      transport_(config.diffusivity, diffusion_settings(config), config.species, std::move(config.sources),
                 config.swe.dim) {
  // The spills and sources live in their operators.
  config_.spills.clear();
  config_.sources.clear();
}

// Start of formulation §5: v^(-1/2) = v^0, dt^(-1) = dt^0, one full density solve.
Simulation::Simulation(particles::FluidParticles particles, SimulationConfig config,
                       const terrain::BedSampler* bed, const terrain::BedLine* line)
    : Simulation(config, bed, line) {
  f_ = std::move(particles);
  transport_.add_species_arrays(f_);
  bool inflow = false;
  for (const auto& b : config_.open_boundaries) inflow = inflow || b.kind == boundaries::OpenBoundaryKind::kInflow;
  if (f_.size() == 0 && !inflow && spills_.empty())
    throw InputError("the scene has no water: no fluid particle was created (and no inflow or spill brings any)");
  if (f_.size() == 0 && inflow && !(config_.open_boundary_spacing > 0.0))
    throw InputError("a run that starts dry needs SimulationConfig::open_boundary_spacing (the particle spacing)");
  if (!(config_.cfl > 0.0)) throw InputError("time.cfl must be positive");
  double h_max = 0.0;
  const auto manning = manning_of_new_particles();
  for (std::size_t i = 0; i < f_.size(); ++i) {
    h_max = std::max(h_max, f_.h0[i]);
    f_.u_full[i] = f_.u[i];
    f_.v_full[i] = f_.v[i];
    f_.rho[i] = f_.rho0[i];
    f_.h[i] = f_.h0[i];
    if (manning) f_.manning[i] = *manning;
  }
  h_max = std::max(h_max, spills_.largest_smoothing_length());
  if (!open_.empty()) {
    open_.start(f_, config_.open_boundary_spacing);
    h_max = std::max(h_max, open_.smoothing_length());
  }
  reference_h_ = h_max;
  connect_solver();
  remove_particles();
  solver_.prepare(f_, true);
  solve_density();
  if (config_.calibrate_masses) calibrate_masses();
  // Spills released at t = 0 join the calibrated water uncalibrated, so their masses stay the
  // volume they bring.
  if (release_spills(true)) {
    remove_particles();
    solver_.prepare(f_, false);
    solve_density();
  }
  update_buffer_states();
  if (refinement_.enabled()) {
    // The reference resolution: the largest initial particle area m / rho0.
    double area = 0.0;
    for (std::size_t i = 0; i < solver_.fluid_count(); ++i) area = std::max(area, f_.mass[i] / f_.rho0[i]);
    refinement_.start(std::max(area, spills_.largest_particle_area()));
  }
  solver_.compute_accelerations(f_);
  watch_.start(f_, solver_.fluid_count(),
               !config_.periodic.any() && open_.free_outflow_only() && !spills_.releases_later());
  double initial = pollutant_mass();
  for (const auto& s : spills_.spills()) initial -= s.ledger().pollutant_in;  // counted as spilled
  if (transport_.start(f_, solver_.fluid_count(), initial)) solver_.refresh_ghosts(f_);
  dt_initial_ = stable_dt();
  dt_prev_ = dt_initial_;
  reset_phase_times();
}

Simulation Simulation::restore(const StateRecord& state, SimulationConfig config,
                               const terrain::BedSampler* bed, const terrain::BedLine* line) {
  return Simulation(RestoreTag{}, state, std::move(config), bed, line);
}

Simulation::Simulation(RestoreTag, const StateRecord& r, SimulationConfig config,
                       const terrain::BedSampler* bed, const terrain::BedLine* line)
    : Simulation(config, bed, line) {
  spills_.restore(r);
  transport_.add_species_arrays(f_);
  const auto& x = r.array("simulation/particles/x");
  f_.resize(x.size());
  for (auto& [name, a] : f_.named_arrays()) *a = r.array(std::string("simulation/particles/") + name, x.size());
  t_ = r.scalar("simulation/t");
  dt_prev_ = r.scalar("simulation/dt_prev");
  dt_initial_ = r.scalar("simulation/dt_initial");
  reference_h_ = r.scalar("simulation/reference_h");
  steps_ = r.integer("simulation/steps");
  watch_.restore(r);
  removal_.restore(r);
  transport_.restore(r);
  refinement_.restore(r);
  open_.restore(r);
  connect_solver();
  // The next step reads only the fluid rows (a^n, v^{n-1/2}, rho, h, psi, bed); ghosts and
  // neighbour lists are rebuilt from them after the drift, as in the original run.
  solver_.prepare(f_, false);
  solver_.refresh_ghosts(f_);
}

void Simulation::save(StateRecord& r) const {
  const std::size_t n = solver_.fluid_count();
  auto& f = const_cast<particles::FluidParticles&>(f_);  // named_arrays() is read here only
  for (auto& [name, a] : f.named_arrays())
    r.arrays[std::string("simulation/particles/") + name].assign(a->begin(), a->begin() + static_cast<std::ptrdiff_t>(n));
  r.scalars["simulation/t"] = t_;
  r.scalars["simulation/dt_prev"] = dt_prev_;
  r.scalars["simulation/dt_initial"] = dt_initial_;
  r.scalars["simulation/reference_h"] = reference_h_;
  r.integers["simulation/steps"] = {steps_};
  watch_.save(r);
  removal_.save(r);
  transport_.save(r);
  refinement_.save(r);
  open_.save(r);
  spills_.save(r);
}

// The solver's view of the run: buffer zones, the reference h of Pi_ij, walls, periodic axes.
void Simulation::connect_solver() {
  if (!open_.empty()) solver_.set_buffer_zones(&open_.zones());
  solver_.set_reference_h(reference_h_);
  solver_.set_virtual_walls(config_.virtual_walls, config_.walls.slip);
  solver_.set_periodic(config_.periodic);
}

void Simulation::solve_density() { density_stats_ = solver_.solve_density(f_); }

// m_i <- m_i rho0_i / rho_i until the summation depth of every particle is its requested initial
// depth (to 1e-12): the summation density is nearly linear in the masses, so a few passes
// converge; h returns to h0 with it.
void Simulation::calibrate_masses() {
  for (int pass = 0; pass < 30; ++pass) {
    double worst = 0.0;
    for (std::size_t i = 0; i < solver_.fluid_count(); ++i) {
      worst = std::max(worst, std::abs(f_.rho[i] / f_.rho0[i] - 1.0));
      f_.mass[i] *= f_.rho0[i] / f_.rho[i];
      f_.rho[i] = f_.rho0[i];
      f_.h[i] = f_.h0[i];
    }
    solver_.prepare(f_, false);
    solve_density();
    if (worst < 1e-12) break;
  }
}

void Simulation::advance(double t_end) {
  while (t_ < t_end) step(t_end);
}

// One step from state n, the accelerations a^n computed at the end of the last one [formulation §5].
void Simulation::step(double t_end) {
  const swe::PhaseTimer step_timer(step_seconds_);
  const std::size_t n = solver_.fluid_count();
  open_.check_data_until(t_, t_end);
  const double dt = next_dt(t_end);
  const bool lands = t_ + dt >= t_end;  // spills settle what they owe at the caller's times
  kick_and_drift(f_, n, {dt, dt_prev_, config_.swe.dim, config_.swe.friction_depth_min});
  reflect_at_walls(n);
  open_.move(dt);
  t_ += dt;
  ++steps_;
  dt_prev_ = dt;
  exchange_open_boundaries();
  const Refinement refined = refine_particles(dt);
  const bool spilled = release_spills(lands);
  remove_particles();
  update_density(dt, refined.changed || spilled, refined.fitted);
  update_buffer_states();
  solver_.compute_accelerations(f_);
  {
    const swe::PhaseTimer transport_timer(transport_seconds_);
    transport_.advance(f_, solver_, t_, dt);
  }
  watch_.check_state(f_, solver_.fluid_count(), place());
  watch_.check_head(f_, solver_.fluid_count(), place(), refinement_.enabled());
}

// The CFL step (stopping the run if it collapsed), landing exactly on t_end without a sliver
// of a step just before it.
double Simulation::next_dt(double t_end) const {
  double dt = stable_dt();
  if (!StabilityWatch::time_step_holds(dt, dt_initial_))
    watch_.time_step_collapsed(dt, dt_initial_, f_, solver_.cfl_limiting_particle(f_), place());
  if (t_ + dt >= t_end || t_ + 1.5 * dt > t_end) dt = std::min(dt, t_end - t_);
  if (t_ + dt >= t_end) dt = t_end - t_;
  return dt;
}

// The CFL step of the fluid and of the buffer and spill particles that will enter it
// (formulation §5, step 1).
double Simulation::stable_dt() const {
  double scale = solver_.cfl_time_scale(f_);
  scale = std::min(scale, open_.cfl_time_scale());
  scale = std::min(scale, spills_.cfl_time_scale(t_));
  return std::min(config_.dt_max, config_.cfl * scale);
}

// A particle that crossed a wall despite the ghosts' repulsion is reflected back; one that left
// through a periodic side re-enters through the far one.
void Simulation::reflect_at_walls(std::size_t n) {
  reflect_at_mirror_walls(f_, n, config_.walls, config_.swe.dim);
  if (config_.virtual_walls) reflect_through_virtual_walls(f_, n, *config_.virtual_walls, solver_);
  boundaries::wrap(config_.periodic, f_, n, config_.swe.dim);
}

// Buffer/fluid exchange after the drift [formulation §4.2, §5 step 8].
void Simulation::exchange_open_boundaries() {
  if (open_.empty()) return;
  solver_.strip_ghosts(f_);
  open_.exchange(f_, manning_of_new_particles());
}

// Splits and merges after the drift [formulation §6, §5 step 7]; the neighbour search, bed
// sampling and density solve that follow treat the new particles like any other.
Simulation::Refinement Simulation::refine_particles(double dt) {
  if (!refinement_.enabled()) return {};
  solver_.strip_ghosts(f_);
  if (!refinement_.apply(f_)) return {};
  // The hexagon (refine.pattern = "hexagon7") is kept as §6.1 publishes it, for comparison.
  const auto& s = refinement_.settings();
  return {true, s.fit_density && s.pattern != refine::SplitPattern::kHexagon7 && fit_refined_density(dt)};
}

// The density fit after a split or merge in still water (refine::fit_density). Targets: the
// predicted density rho (1 + dt psi) of a particle the refinement left alone; for one it made
// or changed, the surface it carries (its parent's predicted level) over the bed at its own
// position. Free: the still particles the refinement made or changed and every still particle
// within kFitRings rings of them; moving particles are left out (their surface is not at
// rest: a dam-break front thins faster than any h can follow). The free rows take references
// h0 = h, rho0 = target, so that the density solve keeps what the fit found. Returns whether
// it ran (the densities are then solved at the drifted positions).
bool Simulation::fit_refined_density(double dt) {
  std::vector<std::uint8_t> changed(refinement_.changed_rows().begin(), refinement_.changed_rows().end());
  bool any = false;
  for (std::size_t i = 0; i < changed.size(); ++i) {
    changed[i] = changed[i] && refine::is_still(f_, i);
    any = any || changed[i];
  }
  if (!any) return false;
  std::vector<double> target(f_.size());
  for (std::size_t i = 0; i < f_.size(); ++i) {
    const double rho = f_.rho[i] * (1.0 + dt * f_.psi[i]);
    target[i] = changed[i] ? rho + kWaterDensity * f_.bed[i] : rho;
  }
  solver_.sample_bed(f_);
  for (std::size_t i = 0; i < f_.size(); ++i)
    if (changed[i]) target[i] -= kWaterDensity * f_.bed[i];
  solver_.prepare(f_, false);
  solver_.predict_density(f_, dt);
  solve_density();
  std::vector<std::uint8_t> roles;
  const auto view = [this] {
    return refine::PairView{solver_.fluid_count(), solver_.neighbour_offsets(), solver_.neighbour_pairs(),
                            solver_.ghost_source()};
  };
  refine::mark_free_rows(f_, view(), changed, kFitRings, roles);
  // Left out too: a daughter the bed lifts above its parent's surface (a shore), whose target
  // no h can reach.
  for (std::size_t i = 0; i < roles.size(); ++i)
    if (!refine::is_still(f_, i) || !(target[i] > 0.0)) roles[i] = refine::kLeftOut;
  fit_rounds(target, roles, view);
  return true;
}

// Rounds of the fit: one that grows an h to the neighbour candidates' reach (the solver's search
// margin) is fitted again on lists rebuilt for the new h. The best round is kept, so that the
// fit never leaves the density further from its targets than the split did.
void Simulation::fit_rounds(std::span<const double> target, std::span<const std::uint8_t> roles,
                            const std::function<refine::PairView()>& view) {
  const std::size_t n = roles.size();
  const auto worst_error = [&] {
    double w = 0.0;
    for (std::size_t i = 0; i < n; ++i)
      if (roles[i] != refine::kLeftOut) w = std::max(w, std::abs(f_.rho[i] / target[i] - 1.0));
    return w;
  };
  struct Lengths {
    std::vector<double> h, h0, rho0;
  } best;
  const auto keep = [&](Lengths& k) {
    k.h.assign(f_.h.begin(), f_.h.begin() + static_cast<std::ptrdiff_t>(n));
    k.h0.assign(f_.h0.begin(), f_.h0.begin() + static_cast<std::ptrdiff_t>(n));
    k.rho0.assign(f_.rho0.begin(), f_.rho0.begin() + static_cast<std::ptrdiff_t>(n));
  };
  keep(best);
  double best_error = worst_error();
  refine::DensityFitSettings settings;
  settings.max_growth = config_.swe.search_margin;
  bool last_is_best = true;
  for (int round = 0; round < kFitRounds; ++round) {
    if (round > 0) solver_.prepare(f_, false);
    const refine::DensityFitResult fit = refine::fit_density(f_, view(), target, roles, settings);
    for (std::size_t i = 0; i < n; ++i)
      if (roles[i] == refine::kFree) {
        f_.h0[i] = f_.h[i];
        f_.rho0[i] = f_.rho[i] = target[i];
      }
    solver_.refresh_ghosts(f_);
    solve_density();
    const double error = worst_error();
    last_is_best = error < best_error;
    if (!last_is_best) break;
    best_error = error;
    keep(best);
    if (!fit.capped && fit.after <= settings.round_tolerance) break;
  }
  if (last_is_best) return;
  std::copy(best.h.begin(), best.h.end(), f_.h.begin());
  std::copy(best.h0.begin(), best.h0.end(), f_.h0.begin());
  std::copy(best.rho0.begin(), best.rho0.end(), f_.rho0.begin());
  solver_.prepare(f_, false);
  solve_density();
}

// The liquid the spills owe by now joins the fluid; `settle` releases all of it.
bool Simulation::release_spills(bool settle) {
  if (spills_.empty()) return false;
  solver_.strip_ghosts(f_);
  return spills_.release(f_, t_, settle, manning_of_new_particles());
}

// Samples the bed at the new positions (formulation §3, §5 step 9), then removes the particles
// that left the domain or the bed [§2.6].
void Simulation::remove_particles() {
  solver_.strip_ghosts(f_);
  solver_.sample_bed(f_);
  removal_.apply(f_, solver_.outside_bed());
  if (f_.size() == 0 && open_.empty() && !spills_.pending(t_))
    throw NumericalError("every water particle has left the domain");
}

// Neighbours, then the density predictor with a full Newton-Raphson solve every nr_every steps
// and whenever new particles came (their rho is only the parent's) [formulation §1.4, §5 step 10].
// `predicted`: the densities were solved at these positions already (the density fit).
void Simulation::update_density(double dt, bool new_particles, bool predicted) {
  solver_.prepare(f_, steps_ % config_.reorder_every == 0);
  if (!predicted) solver_.predict_density(f_, dt);
  if (steps_ % config_.swe.nr_every == 0 || new_particles) solve_density();
  else solver_.finish_density(f_);
}

// Buffer states from the new fluid depths and velocities (Riemann invariants), into the rows.
void Simulation::update_buffer_states() {
  if (open_.empty()) return;
  open_.update_states(f_, solver_.fluid_count(), t_);
  solver_.refresh_ghosts(f_);
}

// The constant Manning n of new particles where no bed samples one.
std::optional<double> Simulation::manning_of_new_particles() const {
  if (bed_ || line_) return std::nullopt;
  return config_.manning;
}

PhaseTimes Simulation::phase_times() const {
  const swe::SolverTimes& s = solver_.times();
  PhaseTimes t{s.neighbours, s.density, s.forces, transport_seconds_, 0.0};
  t.bookkeeping = std::max(0.0, step_seconds_ - s.neighbours - s.density - s.forces - transport_seconds_);
  return t;
}

void Simulation::reset_phase_times() {
  solver_.reset_times();
  step_seconds_ = transport_seconds_ = 0.0;
}

double Simulation::water_mass() const {
  double m = 0.0;
  for (std::size_t i = 0; i < solver_.fluid_count(); ++i) m += f_.mass[i];
  return m;
}

double Simulation::pollutant_mass(std::size_t s) const { return integrate::pollutant_mass(f_, solver_.fluid_count(), s); }

// Each term from the operator that owns it; open-boundary inflow and spills bring species 0 only.
PollutantBalance Simulation::pollutant_balance(std::size_t s) const {
  PollutantBalance b;
  b.initial = transport_.initial_mass(s);
  b.injected = transport_.injected(s);
  b.guard = transport_.guard(s);
  b.decayed = transport_.decayed(s);
  b.produced = transport_.produced(s);
  b.in_domain = pollutant_mass(s);
  b.removed = removal_.pollutant(s);
  if (s > 0) {
    b.boundary_out = open_.species_out(s);
    return b;
  }
  b.not_injected = transport_.source_ledger().not_injected_kg;
  for (const auto& z : open_.zones()) {
    b.boundary_in += z.ledger().pollutant_in;
    b.boundary_out += z.ledger().pollutant_out;
  }
  b.spilled = spills_.pollutant_in();
  return b;
}

double PollutantBalance::relative_residual() const {
  const double scale = std::max(initial + injected + boundary_in + spilled + produced, 1e-300);
  return (in_domain + removed + boundary_out + decayed - initial - injected - boundary_in - spilled - guard -
          produced) /
         scale;
}

}  // namespace sphflood::integrate
