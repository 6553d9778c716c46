// The time loop: leapfrog with variable step, semi-implicit friction, removals, stability watch.
#include "sphflood/integrate/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"

namespace sphflood::integrate {

namespace {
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
}  // namespace

Simulation::Simulation(particles::FluidParticles particles, SimulationConfig config,
                       const terrain::BedSampler* bed, const terrain::BedLine* line)
    : f_(std::move(particles)),
      config_(config),
      bed_(bed),
      line_(line),
      solver_(solver_parameters(config), config.walls, bed, line),
      diffusion_(diffusion_settings(config)) {
  config_.diffusivity.validate();
  config_.refinement.kappa = config_.swe.kappa;  // one kappa: the fluid's
  set_up_species();
  spills_ = std::move(config_.spills);
  config_.spills.clear();
  bool inflow = false;
  for (const auto& b : config_.open_boundaries) inflow = inflow || b.kind == boundaries::OpenBoundaryKind::kInflow;
  if (f_.size() == 0 && !inflow && spills_.empty())
    throw InputError("the scene has no water: no fluid particle was created (and no inflow or spill brings any)");
  if (f_.size() == 0 && inflow && !(config_.open_boundary_spacing > 0.0))
    throw InputError("a run that starts dry needs SimulationConfig::open_boundary_spacing (the particle spacing)");
  if (!(config_.cfl > 0.0)) throw InputError("time.cfl must be positive");
  double h_max = 0.0;
  for (std::size_t i = 0; i < f_.size(); ++i) {
    h_max = std::max(h_max, f_.h0[i]);
    f_.u_full[i] = f_.u[i];
    f_.v_full[i] = f_.v[i];
    f_.rho[i] = f_.rho0[i];
    f_.h[i] = f_.h0[i];
    if (!bed_ && !line_) f_.manning[i] = config_.manning;
  }
  for (const auto& s : spills_) h_max = std::max(h_max, s.smoothing_length());
  reference_h_ = h_max;
  if (!config_.open_boundaries.empty()) {
    // Buffer spacing: given, or the fluid's (median h0 / kappa; kept for checkpoints).
    std::vector<double> h0(f_.h0.begin(), f_.h0.end());
    if (!h0.empty()) std::nth_element(h0.begin(), h0.begin() + static_cast<std::ptrdiff_t>(h0.size() / 2), h0.end());
    const double kappa = config_.swe.kappa;
    const double dx = config_.open_boundary_spacing > 0.0 ? config_.open_boundary_spacing : h0[h0.size() / 2] / kappa;
    open_boundary_spacing_ = dx;
    h_max = std::max(h_max, kappa * dx);  // the buffer particles' h
    reference_h_ = h_max;
    double depth = 0.0;
    for (std::size_t i = 0; i < f_.size(); ++i) depth += f_.rho0[i] / kWaterDensity / static_cast<double>(f_.size());
    for (const auto& b : config_.open_boundaries) {
      b.validate(0.0, 0.0);
      const LineStart start = initial_boundary_depth(b, kappa * dx, depth);
      zones_->emplace_back(b, dx, kappa, config_.swe.dim, 0.0, start.depth, start.wet);
    }
    solver_.set_buffer_zones(zones_.get());
  }
  solver_.set_reference_h(h_max);
  solver_.set_virtual_walls(config_.virtual_walls, config_.walls.slip);
  solver_.set_periodic(config_.periodic);
  // Initial state: bed, neighbours, one full density solve (start of formulation §5).
  remove_particles();
  solver_.prepare(f_, true);
  density_stats_ = solver_.solve_density(f_);
  if (config_.calibrate_masses) {
    // m_i <- m_i rho0_i / rho_i: the summation density is nearly linear in the masses, so a
    // few passes converge; h returns to h0 with it.
    for (int pass = 0; pass < 30; ++pass) {
      double worst = 0.0;
      for (std::size_t i = 0; i < solver_.fluid_count(); ++i) {
        worst = std::max(worst, std::abs(f_.rho[i] / f_.rho0[i] - 1.0));
        f_.mass[i] *= f_.rho0[i] / f_.rho[i];
        f_.rho[i] = f_.rho0[i];
        f_.h[i] = f_.h0[i];
      }
      solver_.prepare(f_, false);
      density_stats_ = solver_.solve_density(f_);
      if (worst < 1e-12) break;
    }
  }
  // Spills released at t = 0 join the calibrated water uncalibrated, so their masses stay the
  // volume they bring.
  if (release_spills(true)) {
    remove_particles();
    solver_.prepare(f_, false);
    density_stats_ = solver_.solve_density(f_);
  }
  if (!zones_->empty()) {
    for (auto& z : *zones_) z.update_states(f_, solver_.fluid_count(), 0.0, config_.open_boundary_invariant);
    solver_.refresh_ghosts(f_);
  }
  if (config_.refinement.enabled) {
    // The reference resolution: the largest initial particle area m / rho0 (§6.1's A_lim is a
    // ratio of it), as an equivalent smoothing length.
    double area = 0.0;
    for (std::size_t i = 0; i < solver_.fluid_count(); ++i) area = std::max(area, f_.mass[i] / f_.rho0[i]);
    for (const auto& s : spills_) area = std::max(area, s.particle_area());
    refiner_.emplace(config_.refinement, config_.swe.dim, config_.swe.kappa * std::sqrt(area));
  }
  solver_.compute_accelerations(f_);
  head_bound_ = initial_head_bound();
  initial_pollutant_ = pollutant_mass();
  for (const auto& s : spills_) initial_pollutant_ -= s.ledger().pollutant_in;  // counted as spilled
  for (std::size_t s = 1; s < species_.size(); ++s) species_terms_[s].initial = pollutant_mass(s);
  for (auto& source : config_.sources) sources_.add(std::move(source));
  config_.sources.clear();
  if (!sources_.empty()) {
    sources_.apply_initial(f_, solver_.fluid_count(), config_.swe.dim, 0.0);
    solver_.refresh_ghosts(f_);
  }
  dt_initial_ = stable_dt();
  dt_prev_ = dt_initial_;
  reset_phase_times();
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

void Simulation::save(StateRecord& r) const {
  const std::size_t n = solver_.fluid_count();
  auto& f = const_cast<particles::FluidParticles&>(f_);  // named_arrays() is read here only
  for (auto& [name, a] : f.named_arrays())
    r.arrays[std::string("simulation/particles/") + name].assign(a->begin(), a->begin() + static_cast<std::ptrdiff_t>(n));
  r.scalars["simulation/t"] = t_;
  r.scalars["simulation/dt_prev"] = dt_prev_;
  r.scalars["simulation/dt_initial"] = dt_initial_;
  r.scalars["simulation/reference_h"] = reference_h_;
  r.scalars["simulation/initial_pollutant"] = initial_pollutant_;
  if (std::isfinite(head_bound_.head))
    r.arrays["simulation/head_bound"] = {head_bound_.head, head_bound_.slack, head_excess_};
  r.integers["simulation/steps"] = {steps_};
  r.integers["simulation/removed"] = {static_cast<std::int64_t>(removed_.outside_domain),
                                      static_cast<std::int64_t>(removed_.outside_bed),
                                      static_cast<std::int64_t>(removed_.h_too_large)};
  r.scalars["simulation/removed_mass"] = removed_.mass;
  r.scalars["simulation/removed_pollutant"] = removed_.pollutant;
  const auto& t = transport_totals_;
  r.integers["simulation/transport"] = {t.calls, t.explicit_substeps, t.max_substeps, t.implicit_steps,
                                        t.cg_iterations, t.tensor_steps};
  r.scalars["simulation/clamp_mass"] = t.clamp_mass;
  if (refiner_) {
    r.scalars["simulation/refine_reference_h"] = refiner_->reference_h();
    r.integers["simulation/refinement"] = {refine_total_.splits,   refine_total_.merges,   refine_total_.refused,
                                           refine_total_.joined,   refine_pending_.splits, refine_pending_.merges,
                                           refine_pending_.refused, refine_pending_.joined};
  }
  // Per species, the terms of its balance (only for a run with [[pollutant]] tables, so that a
  // run without them writes the checkpoint it always wrote).
  if (!config_.species.empty())
    for (std::size_t s = 0; s < species_.size(); ++s) {
      const SpeciesTerms& e = species_terms_[s];
      r.arrays["simulation/species/" + species_[s].name] = {e.initial, e.removed, e.boundary_out,
                                                            e.guard, e.decayed, e.produced};
    }
  sources_.save(r, "sources/");
  for (std::size_t k = 0; k < spills_.size(); ++k) spills_[k].save(r, "simulation/spills/" + std::to_string(k) + "/");
  if (!zones_->empty()) {
    r.scalars["simulation/open_boundary_spacing"] = open_boundary_spacing_;
    for (std::size_t k = 0; k < zones_->size(); ++k)
      (*zones_)[k].save(r, "simulation/open_boundaries/" + std::to_string(k) + "/");
  }
}

Simulation Simulation::restore(const StateRecord& state, SimulationConfig config,
                               const terrain::BedSampler* bed, const terrain::BedLine* line) {
  return Simulation(RestoreTag{}, state, std::move(config), bed, line);
}

Simulation::Simulation(RestoreTag, const StateRecord& r, SimulationConfig config,
                       const terrain::BedSampler* bed, const terrain::BedLine* line)
    : config_(config),
      bed_(bed),
      line_(line),
      solver_(solver_parameters(config), config.walls, bed, line),
      diffusion_(diffusion_settings(config)) {
  config_.diffusivity.validate();
  config_.refinement.kappa = config_.swe.kappa;  // one kappa: the fluid's
  spills_ = std::move(config_.spills);
  config_.spills.clear();
  for (std::size_t k = 0; k < spills_.size(); ++k) spills_[k].restore(r, "simulation/spills/" + std::to_string(k) + "/");
  if (r.arrays.contains("simulation/spills/" + std::to_string(spills_.size()) + "/ledger"))
    throw InputError("checkpoint: it has more spills than this run");
  set_up_species();
  if (!config_.species.empty())
    for (std::size_t s = 0; s < species_.size(); ++s) {
      const auto& e = r.array("simulation/species/" + species_[s].name, 6);
      species_terms_[s] = {e[0], e[1], e[2], e[3], e[4], e[5]};
    }
  const auto& x = r.array("simulation/particles/x");
  f_.resize(x.size());
  for (auto& [name, a] : f_.named_arrays()) {
    *a = r.array(std::string("simulation/particles/") + name, x.size());
  }
  t_ = r.scalar("simulation/t");
  dt_prev_ = r.scalar("simulation/dt_prev");
  dt_initial_ = r.scalar("simulation/dt_initial");
  reference_h_ = r.scalar("simulation/reference_h");
  initial_pollutant_ = r.scalar("simulation/initial_pollutant");
  // A checkpoint without it (an open or periodic domain) leaves the head bound off.
  if (const auto it = r.arrays.find("simulation/head_bound"); it != r.arrays.end() && it->second.size() == 3) {
    head_bound_ = {it->second[0], it->second[1]};
    head_excess_ = it->second[2];
  }
  steps_ = r.integer("simulation/steps");
  const auto& rem = r.integer_list("simulation/removed", 3);
  removed_.outside_domain = static_cast<std::size_t>(rem[0]);
  removed_.outside_bed = static_cast<std::size_t>(rem[1]);
  removed_.h_too_large = static_cast<std::size_t>(rem[2]);
  removed_.mass = r.scalar("simulation/removed_mass");
  removed_.pollutant = r.scalar("simulation/removed_pollutant");
  const auto& tt = r.integer_list("simulation/transport", 6);
  auto& t = transport_totals_;
  t.calls = tt[0], t.explicit_substeps = tt[1], t.max_substeps = static_cast<int>(tt[2]);
  t.implicit_steps = tt[3], t.cg_iterations = tt[4], t.tensor_steps = tt[5];
  t.clamp_mass = r.scalar("simulation/clamp_mass");
  if (config_.refinement.enabled) {
    refiner_.emplace(config_.refinement, config_.swe.dim, r.scalar("simulation/refine_reference_h"));
    const auto& c = r.integer_list("simulation/refinement", 8);
    refine_total_ = {c[0], c[1], c[2], c[3]};
    refine_pending_ = {c[4], c[5], c[6], c[7]};
  }
  for (auto& source : config_.sources) sources_.add(std::move(source));
  config_.sources.clear();
  sources_.restore(r, "sources/");
  if (!config_.open_boundaries.empty()) {
    if (!r.scalars.contains("simulation/open_boundary_spacing"))
      throw InputError("checkpoint: it was written without open boundaries, but this run has some");
    open_boundary_spacing_ = r.scalar("simulation/open_boundary_spacing");
    for (std::size_t k = 0; k < config_.open_boundaries.size(); ++k) {
      zones_->emplace_back(config_.open_boundaries[k], open_boundary_spacing_, config_.swe.kappa, config_.swe.dim, 0.0,
                           0.0);
      zones_->back().restore(r, "simulation/open_boundaries/" + std::to_string(k) + "/");
    }
    if (r.arrays.contains("simulation/open_boundaries/" + std::to_string(zones_->size()) + "/x"))
      throw InputError("checkpoint: it has more open boundaries than this run");
    solver_.set_buffer_zones(zones_.get());
  } else if (r.scalars.contains("simulation/open_boundary_spacing")) {
    throw InputError("checkpoint: it was written with open boundaries, but this run has none");
  }
  solver_.set_periodic(config_.periodic);
  solver_.set_reference_h(reference_h_);
  solver_.set_virtual_walls(config_.virtual_walls, config_.walls.slip);
  // The next step reads only the fluid rows (a^n, v^{n-1/2}, rho, h, psi, bed); ghosts and
  // neighbour lists are rebuilt from them after the drift, as in the original run.
  solver_.prepare(f_, false);
  solver_.refresh_ghosts(f_);
}

double Simulation::pollutant_mass(std::size_t s) const {
  const std::vector<double>& c = f_.concentration(s);
  double m = 0.0;
  for (std::size_t i = 0; i < solver_.fluid_count(); ++i) m += f_.mass[i] / kWaterDensity * c[i];
  return m;
}

// kg the sources released of species s (the ledger's total when there is one species).
double Simulation::injected(std::size_t s) const {
  const auto& ledger = sources_.ledger();
  if (species_.size() == 1) return ledger.injected_kg;
  double kg = 0.0;
  for (std::size_t k = 0; k < sources_.size(); ++k)
    if (sources_.sources()[k].species == s) kg += ledger.per_source[k].injected_kg;
  return kg;
}

PollutantBalance Simulation::pollutant_balance(std::size_t s) const {
  PollutantBalance b;
  const SpeciesTerms& e = species_terms_[s];
  b.injected = injected(s);
  b.in_domain = pollutant_mass(s);
  b.decayed = e.decayed;
  b.produced = e.produced;
  if (s > 0) {
    // Open-boundary inflow and spills bring species 0 only.
    b.initial = e.initial;
    b.guard = e.guard;
    b.removed = e.removed;
    b.boundary_out = e.boundary_out;
    return b;
  }
  b.initial = initial_pollutant_;
  b.not_injected = sources_.ledger().not_injected_kg;
  b.guard = transport_totals_.clamp_mass;
  b.removed = removed_.pollutant;
  for (const auto& z : *zones_) {
    b.boundary_in += z.ledger().pollutant_in;
    b.boundary_out += z.ledger().pollutant_out;
  }
  for (const auto& sp : spills_) b.spilled += sp.ledger().pollutant_in;
  return b;
}

double PollutantBalance::relative_residual() const {
  const double scale = std::max(initial + injected + boundary_in + spilled + produced, 1e-300);
  return (in_domain + removed + boundary_out + decayed - initial - injected - boundary_in - spilled - guard -
          produced) /
         scale;
}

// The species list (one conservative pollutant when the config names none), checked, and the
// arrays of species 1, 2, ... on the particles.
void Simulation::set_up_species() {
  species_ = config_.species.empty() ? std::vector<transport::Species>{transport::Species{}} : config_.species;
  const std::size_t count = species_.size();
  for (std::size_t s = 0; s < count; ++s) {
    const auto& sp = species_[s];
    if (!(sp.decay_rate >= 0.0 && std::isfinite(sp.decay_rate)))
      throw InputError("pollutant '" + sp.name + "': its decay rate must be a finite number >= 0 (1/s)");
    if (sp.daughter >= 0 && !(static_cast<std::size_t>(sp.daughter) > s && static_cast<std::size_t>(sp.daughter) < count))
      throw InputError("pollutant '" + sp.name + "': its daughter must be a later species of the run");
    if (!(sp.yield >= 0.0 && std::isfinite(sp.yield)))
      throw InputError("pollutant '" + sp.name + "': its yield must be a finite number >= 0");
  }
  for (const auto& src : config_.sources)
    if (src.species >= count)
      throw InputError("source '" + src.name + "' releases species " + std::to_string(src.species) + ", but the run has " +
                       std::to_string(count));
  if (f_.species_conc.empty() && count > 1) {
    std::vector<std::string> keys;
    for (std::size_t s = 1; s < count; ++s) keys.push_back("conc_" + species_[s].name);
    f_.add_species(keys);
  }
  if (f_.species_conc.size() != count - 1)
    throw InputError("the particles carry " + std::to_string(f_.species_conc.size() + 1) + " species, the run has " +
                     std::to_string(count));
  species_terms_.assign(count, SpeciesTerms{});
  decays_ = transport::any_decay(species_);
}

// Exact first-order decay and ingrowth over the step (after diffusion: for a rate uniform in
// space the two commute, so the splitting adds no error of its own).
void Simulation::decay(double dt) {
  transport::decay_species(f_, solver_.fluid_count(), species_, dt, decay_step_);
  for (std::size_t s = 0; s < species_.size(); ++s) {
    species_terms_[s].decayed += decay_step_.decayed[s];
    species_terms_[s].produced += decay_step_.produced[s];
  }
  solver_.refresh_ghosts(f_);
}

double Simulation::water_mass() const {
  double m = 0.0;
  for (std::size_t i = 0; i < solver_.fluid_count(); ++i) m += f_.mass[i];
  return m;
}

// The interior depth a boundary starts from where it imposes none: the mean depth of the water
// within 2 h of its line; on a dry line the depth at which the imposed inflow is critical
// (Fr = 1: d = (q^2/g)^(1/3) for a discharge, u^2/g for a velocity); else `fallback`.
Simulation::LineStart Simulation::initial_boundary_depth(const boundaries::OpenBoundary& b, double h,
                                                         double fallback) const {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < f_.size(); ++i) {
    const Vec2 l = b.local(Vec2(f_.x[i], f_.y[i]));
    const bool along = config_.swe.dim == 1 || (l.y() >= 0.0 && l.y() <= b.length());
    if (along && std::abs(l.x()) <= 2.0 * h) {
      sum += f_.rho0[i] / kWaterDensity;
      ++count;
    }
  }
  if (count > 0) return {sum / static_cast<double>(count), true};
  const auto bc = b.imposed(0.0);
  if (std::isfinite(bc.unit_discharge) && bc.unit_discharge > 0.0)
    return {std::cbrt(bc.unit_discharge * bc.unit_discharge / kGravity), false};
  if (std::isfinite(bc.velocity) && bc.velocity > 0.0) return {bc.velocity * bc.velocity / kGravity, false};
  return {fallback, false};
}

// The CFL step of the fluid and of the buffer particles that will enter it (formulation §5).
double Simulation::stable_dt() const {
  double scale = solver_.cfl_time_scale(f_);
  for (const auto& z : *zones_) scale = std::min(scale, z.cfl_time_scale());
  for (const auto& s : spills_) scale = std::min(scale, s.cfl_time_scale(t_));
  return std::min(config_.dt_max, config_.cfl * scale);
}

// The liquid the spills owe by now as new (or grown) fluid particles, on the fluid rows with the
// ghosts stripped; `settle` releases all of it (see boundaries::Spill). Returns whether any came.
bool Simulation::release_spills(bool settle) {
  if (spills_.empty()) return false;
  solver_.strip_ghosts(f_);
  const std::size_t before = f_.size();
  bool changed = false;
  for (auto& s : spills_) changed = s.release_until(f_, t_, settle) || changed;
  if (!bed_ && !line_)
    for (std::size_t i = before; i < f_.size(); ++i) f_.manning[i] = config_.manning;
  return changed;
}

// Whether a spill has liquid still to release (the domain may be dry until then).
bool Simulation::spills_pending() const {
  return std::any_of(spills_.begin(), spills_.end(),
                     [this](const boundaries::Spill& s) { return t_ < s.release().end() || !s.settled(t_); });
}

void Simulation::advance(double t_end) {
  while (t_ < t_end) step(t_end);
}

// Buffer/fluid exchange after the drift [formulation §4.2]: buffer particles that crossed into
// the domain join the fluid, fluid particles in a buffer strip leave it (ledgers per boundary).
void Simulation::exchange_open_boundaries() {
  solver_.strip_ghosts(f_);
  const std::size_t n = f_.size();
  keep_.assign(n, 1);
  for (auto& z : *zones_) z.exchange(f_, keep_.size(), keep_);
  // The zones count species 0 of what they took; the other species leave with it.
  for (std::size_t i = 0; i < n && species_terms_.size() > 1; ++i)
    if (!keep_[i])
      for (std::size_t s = 1; s < species_terms_.size(); ++s)
        species_terms_[s].boundary_out += f_.mass[i] / kWaterDensity * f_.species_conc[s - 1][i];
  if (!bed_ && !line_)
    for (std::size_t i = n; i < f_.size(); ++i) f_.manning[i] = config_.manning;
  f_.compact(keep_);
}

// One leapfrog step from state n [formulation §5]:
//   v^{n+1/2} = v^{n-1/2} + a^n (dt^n + dt^{n-1}) / 2,   v^{n+1} ~ v^{n+1/2} + a^n dt^n / 2,
//   x^{n+1} = x^n + dt^n v^{n+1/2},
// with Manning friction fully implicit (backward Euler in S_f, solved in closed form), which
// stays stable, never reverses the flow and gives Manning's velocity at 1 mm depths.
void Simulation::step(double t_end) {
  const swe::PhaseTimer step_timer(step_seconds_);
  const std::size_t n = solver_.fluid_count();
  if (!zones_->empty() && t_end > covered_until_) {
    // A hydrograph that ends before the run does is refused before the run goes past it.
    for (const auto& z : *zones_) z.boundary().validate(t_, t_end);
    covered_until_ = t_end;
  }
  // The accelerations a^n of the current state were computed at the end of the last step.
  double dt = stable_dt();
  if (!(dt >= 1e-4 * dt_initial_)) {
    std::ostringstream m;
    const std::size_t i = solver_.cfl_limiting_particle(f_);
    m << "time step collapsed to " << dt << " s at t = " << t_ << " s, step " << steps_ << " (initial "
      << dt_initial_ << " s): the flow is unstable or a particle is isolated at a front; the step is "
      << "set by particle " << i << " at local (" << f_.x[i] << ", " << f_.y[i] << ") m with speed "
      << std::hypot(f_.u_full[i], f_.v_full[i]) << " m/s, depth " << f_.depth[i] << " m, h " << f_.h[i]
      << " m (h0 " << f_.h0[i] << " m); term: the CFL limit h / (|v| + sqrt(g d)), "
      << (std::hypot(f_.u_full[i], f_.v_full[i]) > std::sqrt(kGravity * std::max(f_.depth[i], 0.0))
              ? "dominated by the flow speed |v| (the acceleration blew up)"
              : (f_.h[i] < 0.5 * f_.h0[i] ? "dominated by a collapsed smoothing length h"
                                           : "dominated by the wave celerity sqrt(g d) (a depth spike)"));
    throw NumericalError(m.str());
  }
  // Land exactly on t_end; avoid a sliver of a step just before it.
  if (t_ + dt >= t_end || t_ + 1.5 * dt > t_end) dt = std::min(dt, t_end - t_);
  if (t_ + dt >= t_end) dt = t_end - t_;
  const bool lands = t_ + dt >= t_end;  // spills settle what they owe at the caller's times
  const double kick = 0.5 * (dt + dt_prev_);
  const double g = kGravity, dmin = config_.swe.friction_depth_min;
  const bool two_d = config_.swe.dim == 2;

#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double nn = f_.manning[i];
    // Friction coefficient c = g n^2 / d^{4/3}: S_f = c |v| v.
    const double c = nn > 0.0 ? g * nn * nn / std::pow(std::max(f_.depth[i], dmin), 4.0 / 3.0) : 0.0;
    // Backward Euler in the friction term: v = v* - tau c |v| v has the magnitude
    // |v| = 2 |v*| / (1 + sqrt(1 + 4 tau c |v*|)), so v = v* 2 / (1 + sqrt(1 + 4 tau c |v*|)).
    // Unconditionally stable, never reverses the flow, and exact in steady uniform flow.
    const auto implicit = [c](double& u, double& v, double tau) {
      if (c <= 0.0) return;
      const double speed = std::sqrt(u * u + v * v);
      const double factor = 2.0 / (1.0 + std::sqrt(1.0 + 4.0 * tau * c * speed));
      u *= factor;
      v *= factor;
    };
    double u = f_.u[i] + f_.ax[i] * kick;
    double v = two_d ? f_.v[i] + f_.ay[i] * kick : 0.0;
    implicit(u, v, kick);
    f_.u[i] = u;
    f_.v[i] = v;
    double uf = u + 0.5 * dt * f_.ax[i];
    double vf = two_d ? v + 0.5 * dt * f_.ay[i] : 0.0;
    implicit(uf, vf, 0.5 * dt);
    f_.u_full[i] = uf;
    f_.v_full[i] = vf;
    f_.x[i] += dt * u;
    if (two_d) f_.y[i] += dt * v;
  }
  // A particle that crossed a wall despite the ghosts' repulsion is reflected back.
  const auto& w = config_.walls;
  if (w.any()) {
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
    for (std::size_t i = 0; i < n; ++i) {
      if (w.x_min == w.x_min && f_.x[i] < w.x_min) f_.x[i] = 2 * w.x_min - f_.x[i], f_.u[i] = -f_.u[i], f_.u_full[i] = -f_.u_full[i];
      if (w.x_max == w.x_max && f_.x[i] > w.x_max) f_.x[i] = 2 * w.x_max - f_.x[i], f_.u[i] = -f_.u[i], f_.u_full[i] = -f_.u_full[i];
      if (two_d && w.y_min == w.y_min && f_.y[i] < w.y_min) f_.y[i] = 2 * w.y_min - f_.y[i], f_.v[i] = -f_.v[i], f_.v_full[i] = -f_.v_full[i];
      if (two_d && w.y_max == w.y_max && f_.y[i] > w.y_max) f_.y[i] = 2 * w.y_max - f_.y[i], f_.v[i] = -f_.v[i], f_.v_full[i] = -f_.v_full[i];
    }
  }
  if (config_.virtual_walls) reflect_through_virtual_walls(n);
  boundaries::wrap(config_.periodic, f_, n, config_.swe.dim);  // re-enter through the far side
  // Buffer particles move along the normal with their velocity [§4.2, §5 step 5].
  for (auto& z : *zones_) z.move(dt);
  t_ += dt;
  ++steps_;
  dt_prev_ = dt;

  if (!zones_->empty()) exchange_open_boundaries();
  // New particles need the full density solve (their rho is only the parent's).
  const bool refined = refiner_ && refine_particles();
  const bool spilled = release_spills(lands);
  remove_particles();
  solver_.prepare(f_, steps_ % config_.reorder_every == 0);
  solver_.predict_density(f_, dt);
  if (steps_ % config_.swe.nr_every == 0 || refined || spilled)
    density_stats_ = solver_.solve_density(f_);
  else
    solver_.finish_density(f_);
  if (!zones_->empty()) {
    // Buffer states from the new fluid depths and velocities (Riemann invariants), into the rows.
    for (auto& z : *zones_) z.update_states(f_, solver_.fluid_count(), t_, config_.open_boundary_invariant);
    solver_.refresh_ghosts(f_);
  }
  solver_.compute_accelerations(f_);
  // Pollutant diffusion over this step on the new positions (operator splitting; advection is
  // the particle motion itself). Nothing at all is done when D = 0.
  {
    const swe::PhaseTimer transport_timer(transport_seconds_);
    if (config_.diffusivity.active()) diffuse(dt);
    if (decays_) decay(dt);
    // The ghosts carry C only where a source changed it (no injection, no change: a released
    // instantaneous source or a continuous one outside its window costs nothing).
    if (!sources_.empty() &&
        sources_.apply(f_, solver_.fluid_count(), config_.swe.dim, t_ - dt, t_).injected_kg != 0.0)
      solver_.refresh_ghosts(f_);
  }
  check_state();
  check_head();
}

// Pollutant diffusion over one flow step with D evaluated at the state of the step's end.
void Simulation::diffuse(double dt) {
  const std::size_t n = solver_.fluid_count();
  transport::evaluate_diffusivity(config_.diffusivity, f_, n, config_.swe.dim, diffusivity_);
  diffusion_stats_ = diffusion_.advance(f_, n, diffusivity_, solver_.neighbour_offsets(), solver_.row_source(), dt,
                                        {solver_.within_candidates(), solver_.within_counts(), solver_.within_gradients()});
  solver_.refresh_ghosts(f_);
  auto& t = transport_totals_;
  if (diffusion_stats_.substeps == 0) return;
  ++t.calls;
  if (diffusion_stats_.implicit) {
    ++t.implicit_steps;
    t.cg_iterations += diffusion_stats_.cg_iterations;
  } else {
    t.explicit_substeps += diffusion_stats_.substeps;
    t.max_substeps = std::max(t.max_substeps, diffusion_stats_.substeps);
  }
  if (diffusion_stats_.tensor) ++t.tensor_steps;
  t.limiter_rows += diffusion_stats_.limiter_rows;
  t.quiet_rows += diffusion_stats_.quiet_rows;
  t.clamp_mass += diffusion_stats_.clamp_mass;
  for (std::size_t s = 0; s < diffusion_stats_.species_clamp_mass.size(); ++s)
    species_terms_[s + 1].guard += diffusion_stats_.species_clamp_mass[s];
}

// The ghosts repel particles from a wall but cannot stop every particle of a violent impact
// within one step; a particle found behind the wall (behind the nearest virtual particle's
// face) is reflected back across it with its normal velocity reversed, so water never leaks.
void Simulation::reflect_through_virtual_walls(std::size_t n) {
  const auto& walls = *config_.virtual_walls;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    // Up to two reflections: a particle that ran into a corner can be behind two faces.
    for (int pass = 0; pass < 2; ++pass) {
      const Vec2 p(f_.x[i], f_.y[i]);
      // The face patch the particle is behind: a virtual particle whose face (half a spacing
      // either side along the wall) lies over the particle, closest to it along the normal.
      double best = -std::numeric_limits<double>::infinity();
      const boundaries::VirtualParticle* face = nullptr;
      // A particle moves at most CFL min(h, h_b) per step, so it can only be a little behind a
      // face it crossed: faces more than h0 away are not its business. (Searching 2 h instead
      // let an isolated particle with a grown h find itself "behind" a building 400 m away and
      // be flung across the valley.)
      const double reach = std::max(std::min(2.0 * f_.h[i], 2.0 * f_.h0[i]), 1e-12);
      // No virtual particle within reach (most particles, by the ghost walk's record): nothing
      // to search. The margin covers the rounding of the bound.
      if (solver_.wall_distance_at_least(i, p.x(), p.y()) > reach * (1.0 + 1e-9)) break;
      walls.for_each_within(p, reach, [&](std::size_t v) {
        const auto& vp = walls[v];
        if (vp.corner_extension) return;
        const Vec2 r = p - vp.x;
        const double behind = r.dot(vp.n);
        if (behind >= 0.0 || behind < -f_.h0[i]) return;
        const double lateral = (r - behind * vp.n).norm();
        if (lateral <= 0.75 * vp.dx && behind > best) best = behind, face = &vp;
      });
      if (!face) break;
      const Vec2 q = p - 2.0 * best * face->n;
      f_.x[i] = q.x();
      f_.y[i] = q.y();
      const auto flip = [&](double& u, double& v) {
        const Vec2 w(u, v);
        const double wn = w.dot(face->n);
        if (wn < 0.0) {
          const Vec2 out = w - 2.0 * wn * face->n;
          u = out.x();
          v = out.y();
        }
      };
      flip(f_.u[i], f_.v[i]);
      flip(f_.u_full[i], f_.v_full[i]);
    }
  }
}

// Splits and merges on the fluid rows (ghosts stripped) after the drift [formulation §6]; the
// neighbour search, bed sampling and density solve that follow treat the new particles like
// any other. Returns whether anything changed.
bool Simulation::refine_particles() {
  solver_.strip_ghosts(f_);
  const std::size_t before = f_.size();
  const refine::RefinementCounts c =
      refiner_->apply(f_, [this](double x, double y, double r) { return can_place_daughters(x, y, r); },
                      [this](double x, double y) { return mirror_wall_gap(x, y); });
  refine_total_ += c;
  refine_pending_ += c;
  // Daughters across a periodic side re-enter through the other one, as moving particles do.
  if (c.splits > 0) boundaries::wrap(config_.periodic, f_, f_.size(), config_.swe.dim);
  return f_.size() != before || c.merges > 0;
}

// Distance from (x, y) to the nearest side of the wall box, whose mirror ghosts image the
// particles (sides not set are NaN and skipped).
double Simulation::mirror_wall_gap(double x, double y) const {
  const auto& w = config_.walls;
  double gap = std::numeric_limits<double>::infinity();
  for (const double d : {x - w.x_min, w.x_max - x, y - w.y_min, w.y_max - y})
    if (d == d) gap = std::min(gap, d);
  return gap;
}

// Daughters on a hexagon of radius r around (x, y) must land inside the walls and the domain
// box (across a periodic side they are wrapped), clear of virtual walls and of open-boundary
// buffers: a daughter behind a wall would be reflected or removed, and one in a buffer strip
// would leave the fluid at once.
bool Simulation::can_place_daughters(double x, double y, double r) const {
  const auto& w = config_.walls;
  const auto& c = config_;
  if (x - r < w.x_min || x + r > w.x_max || y - r < w.y_min || y + r > w.y_max) return false;  // NaN: no wall
  if (x - r < c.x_lo || x + r > c.x_hi || y - r < c.y_lo || y + r > c.y_hi) return false;
  if (c.virtual_walls) {
    bool near = false;
    // A wall within 2 r (its virtual particles sit half a spacing inside their face).
    c.virtual_walls->for_each_within(Vec2(x, y), 2.0 * r, [&](std::size_t) { near = true; });
    if (near) return false;
  }
  for (const auto& z : *zones_) {
    const auto& b = z.particles();
    const double reach = r + z.width();
    for (std::size_t k = 0; k < b.x.size(); ++k)
      if (std::hypot(b.x[k] - x, b.y[k] - y) < reach) return false;
  }
  return true;
}

// Samples the bed at the new positions, then removes, and counts with their mass, the particles
// that left the domain box or the bed cloud, or whose h exceeds h_removal_factor h0 [§2.6].
void Simulation::remove_particles() {
  solver_.strip_ghosts(f_);
  solver_.sample_bed(f_);
  const auto& off = solver_.outside_bed();
  const std::size_t n = f_.size();
  keep_.resize(n);
  const auto& c = config_;
  const auto outside = [&](std::size_t i) {
    return f_.x[i] < c.x_lo || f_.x[i] > c.x_hi || (c.swe.dim == 2 && (f_.y[i] < c.y_lo || f_.y[i] > c.y_hi));
  };
  const auto too_big = [&](std::size_t i) { return f_.h[i] > c.swe.h_removal_factor * f_.h0[i]; };
  // The flags in parallel; the tallies (sums in particle order, so the same for any thread
  // count) only over the few particles that go, and only in a step where some do.
  bool any = false;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static) reduction(|| : any)
  for (std::size_t i = 0; i < n; ++i) {
    const bool go = outside(i) || too_big(i) || off[i] != 0;
    keep_[i] = go ? 0 : 1;
    any = any || go;
  }
  if (any)
    for (std::size_t i = 0; i < n; ++i) {
      if (keep_[i]) continue;
      removed_.mass += f_.mass[i];
      removed_.pollutant += f_.mass[i] / kWaterDensity * f_.conc[i];
      for (std::size_t s = 1; s < species_terms_.size(); ++s)
        species_terms_[s].removed += f_.mass[i] / kWaterDensity * f_.species_conc[s - 1][i];
      if (outside(i)) ++removed_.outside_domain;
      else if (off[i] != 0) ++removed_.outside_bed;
      else ++removed_.h_too_large;
    }
  if (any) f_.compact(keep_);
  if (f_.size() == 0 && zones_->empty() && !spills_pending()) throw NumericalError("every water particle has left the domain");
}

// The per-step stability watch: the first non-finite or negative quantity stops the run with
// the particle, its position and the term that broke.
void Simulation::check_state() const {
  // The term: the first quantity of the step's chain (density/h solve -> accelerations ->
  // kick -> drift) that is broken.
  const auto broken = [this](std::size_t i) -> const char* {
    if (!(f_.depth[i] > 0.0) || !std::isfinite(f_.depth[i])) return "depth (term: the density/h solve)";
    if (!std::isfinite(f_.ax[i]) || !std::isfinite(f_.ay[i])) return "acceleration (term: the pressure, stabilisation and bed forces)";
    if (!std::isfinite(f_.u[i]) || !std::isfinite(f_.v[i])) return "velocity (term: the kick with friction)";
    if (!std::isfinite(f_.x[i]) || !std::isfinite(f_.y[i])) return "position (term: the drift)";
    return nullptr;
  };
  // The first broken particle by index (a min reduction: the same one for any thread count).
  const std::size_t n = solver_.fluid_count();
  std::size_t first = n;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static) reduction(min : first)
  for (std::size_t i = 0; i < n; ++i)
    if (broken(i)) first = std::min(first, i);
  if (first == n) return;
  const std::size_t i = first;
  std::ostringstream m;
  m << "non-finite or negative " << broken(i) << " of particle " << i << " at (" << f_.x[i] << ", " << f_.y[i]
    << ") m, t = " << t_ << " s, step " << steps_ << " (depth " << f_.depth[i] << " m, h " << f_.h[i] << " m)";
  throw NumericalError(m.str());
}

Simulation::HeadBound Simulation::initial_head_bound() const {
  HeadBound b;
  if (config_.periodic.any() || solver_.fluid_count() == 0) return b;
  for (const auto& z : *zones_)
    if (!z.boundary().free_outflow()) return b;  // water from outside may stand higher
  for (const auto& s : spills_)
    if (s.release().end() > 0.0) return b;  // water yet to come may stand higher
  double head = -std::numeric_limits<double>::infinity(), deepest = 0.0;
  for (std::size_t i = 0; i < solver_.fluid_count(); ++i) {
    const double v2 = f_.u_full[i] * f_.u_full[i] + f_.v_full[i] * f_.v_full[i];
    head = std::max(head, f_.bed[i] + f_.depth[i] + 0.5 * v2 / kGravity);
    deepest = std::max(deepest, f_.depth[i]);
  }
  b.head = head;
  b.slack = 0.25 * deepest;
  return b;
}

// The physical bound of a closed domain (or one open only through free outflows): friction,
// bores and outflow only take energy away, so no water surface rises above the initial largest
// energy head H0. A particle's surface b + d carries
// the summation depth, smoothed over its support: on a bank it may stand up to the bed relief
// of that support, 2 max(h, h0) |grad b|, above the water's true level; single particles at a
// wall corner or pressed against a wall by a reflected bore stand up to 29 % of the deepest
// initial water above that (measured on the laboratory flume and the verify basins). Piling is
// water, not one particle: the run fails when more than 1 % of the water mass stands more than
// 25 % of the deepest initial water above H0 plus relief, or any particle more than 50 % (the
// balanced form on the canyon sample: 46.5 m, with 25 % = 11.9 m).
void Simulation::check_head() {
  if (!std::isfinite(head_bound_.head)) return;
  const std::size_t n = solver_.fluid_count();
  const auto excess = [&](std::size_t i) {
    const double relief = 2.0 * std::max(f_.h[i], f_.h0[i]) * std::hypot(f_.bed_dx[i], f_.bed_dy[i]);
    return f_.bed[i] + f_.depth[i] - (head_bound_.head + relief);
  };
  std::size_t worst = n;  // the first particle beyond two allowances, else the first beyond one
  std::size_t first_far = n, first_over = n;
  double largest = head_excess_, mass_over = 0.0, mass = 0.0;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static) \
    reduction(min : first_far, first_over) reduction(max : largest) reduction(+ : mass_over, mass)
  for (std::size_t i = 0; i < n; ++i) {
    const double e = excess(i);
    largest = std::max(largest, e);
    mass += f_.mass[i];
    if (e > head_bound_.slack) {
      mass_over += f_.mass[i];
      first_over = std::min(first_over, i);
    }
    if (e > 2.0 * head_bound_.slack) first_far = std::min(first_far, i);
  }
  head_excess_ = largest;
  if (first_far < n) worst = first_far;
  else if (mass_over > 0.01 * mass) worst = first_over;
  const std::size_t first = worst;
  if (first == n) return;
  const std::size_t i = first;
  std::ostringstream m;
  m << "the water surface of particle " << i << " at (" << f_.x[i] << ", " << f_.y[i] << ") m stands at "
    << f_.bed[i] + f_.depth[i] << " m, " << excess(i) << " m above the initial largest energy head " << head_bound_.head
    << " m and the bed relief of its support, with " << 100.0 * mass_over / mass << " % of the water more than "
    << head_bound_.slack << " m above it, at t = " << t_ << " s, step " << steps_ << " (depth " << f_.depth[i] << " m, h "
    << f_.h[i] << " m; term: the energy-head bound of a domain without inflow): no flow can raise water there, so the "
       "solution has failed (water piled up by the pressure form, clumped particles or too long a step; try "
       "swe.pressure = \"blended\", a smaller time.cfl or a finer spacing"
    << (config_.refinement.enabled ? ", or refine.enabled = false: split particles can pile up in deep fast water)"
                                   : ")");
  throw NumericalError(m.str());
}

}  // namespace sphflood::integrate
