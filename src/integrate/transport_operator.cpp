// Pollutant transport in the time loop: species set-up, diffusion, decay, sources, their ledger.
#include "sphflood/integrate/transport_operator.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"

namespace sphflood::integrate {

namespace {

const std::string kPrefix = "simulation/transport/";

std::vector<transport::Species> species_or_default(const std::vector<transport::Species>& species) {
  return species.empty() ? std::vector<transport::Species>{transport::Species{}} : species;
}

void check_species(const std::vector<transport::Species>& species, const std::vector<transport::Source>& sources) {
  const std::size_t count = species.size();
  for (std::size_t s = 0; s < count; ++s) {
    const auto& sp = species[s];
    if (!(sp.decay_rate >= 0.0 && std::isfinite(sp.decay_rate)))
      throw InputError("pollutant '" + sp.name + "': its decay rate must be a finite number >= 0 (1/s)");
    if (sp.daughter >= 0 && !(static_cast<std::size_t>(sp.daughter) > s && static_cast<std::size_t>(sp.daughter) < count))
      throw InputError("pollutant '" + sp.name + "': its daughter must be a later species of the run");
    if (!(sp.yield >= 0.0 && std::isfinite(sp.yield)))
      throw InputError("pollutant '" + sp.name + "': its yield must be a finite number >= 0");
  }
  for (const auto& src : sources)
    if (src.species >= count)
      throw InputError("source '" + src.name + "' releases species " + std::to_string(src.species) + ", but the run has " +
                       std::to_string(count));
}

}  // namespace

double pollutant_mass(const particles::FluidParticles& f, std::size_t n, std::size_t s) {
  const std::vector<double>& c = f.concentration(s);
  double m = 0.0;
  for (std::size_t i = 0; i < n; ++i) m += f.mass[i] / kWaterDensity * c[i];
  return m;
}

TransportOperator::TransportOperator(transport::DiffusivityParameters diffusivity,
                                     transport::DiffusionSettings diffusion,
                                     const std::vector<transport::Species>& species,
                                     std::vector<transport::Source> sources, int dim)
    : diffusivity_parameters_(std::move(diffusivity)),
      diffusion_(std::move(diffusion)),
      dim_(dim),
      species_(species_or_default(species)),
      named_species_(!species.empty()),
      decays_(transport::any_decay(species_)),
      terms_(species_.size()) {
  diffusivity_parameters_.validate();
  check_species(species_, sources);
  for (auto& source : sources) sources_.add(std::move(source));
}

void TransportOperator::add_species_arrays(particles::FluidParticles& f) const {
  const std::size_t count = species_.size();
  if (f.species_conc.empty() && count > 1) {
    std::vector<std::string> keys;
    for (std::size_t s = 1; s < count; ++s) keys.push_back("conc_" + species_[s].name);
    f.add_species(keys);
  }
  if (f.species_conc.size() != count - 1)
    throw InputError("the particles carry " + std::to_string(f.species_conc.size() + 1) + " species, the run has " +
                     std::to_string(count));
}

bool TransportOperator::start(particles::FluidParticles& f, std::size_t n, double initial_species0) {
  initial_pollutant_ = initial_species0;
  for (std::size_t s = 1; s < species_.size(); ++s) terms_[s].initial = pollutant_mass(f, n, s);
  if (sources_.empty()) return false;
  sources_.apply_initial(f, n, dim_, 0.0);
  return true;
}

void TransportOperator::advance(particles::FluidParticles& f, swe::SweSolver& solver, double t, double dt) {
  if (diffusivity_parameters_.active()) diffuse(f, solver, dt);
  if (decays_) decay(f, solver, dt);
  // The ghosts carry C only where a source changed it (no injection, no change: a released
  // instantaneous source or a continuous one outside its window costs nothing).
  if (!sources_.empty() && sources_.apply(f, solver.fluid_count(), dim_, t - dt, t).injected_kg != 0.0)
    solver.refresh_ghosts(f);
}

// Diffusion over one flow step with D evaluated at the state of the step's end, on the pairs
// the force pass found.
void TransportOperator::diffuse(particles::FluidParticles& f, swe::SweSolver& solver, double dt) {
  const std::size_t n = solver.fluid_count();
  transport::evaluate_diffusivity(diffusivity_parameters_, f, n, dim_, diffusivity_);
  stats_ = diffusion_.advance(f, n, diffusivity_, solver.neighbour_offsets(), solver.row_source(), dt,
                              solver.support_pairs());
  solver.refresh_ghosts(f);
  auto& t = totals_;
  if (stats_.substeps == 0) return;
  ++t.calls;
  if (stats_.implicit) {
    ++t.implicit_steps;
    t.cg_iterations += stats_.cg_iterations;
  } else {
    t.explicit_substeps += stats_.substeps;
    t.max_substeps = std::max(t.max_substeps, stats_.substeps);
  }
  if (stats_.tensor) ++t.tensor_steps;
  t.limiter_rows += stats_.limiter_rows;
  t.quiet_rows += stats_.quiet_rows;
  t.clamp_mass += stats_.clamp_mass;
  for (std::size_t s = 0; s < stats_.species_clamp_mass.size(); ++s) terms_[s + 1].guard += stats_.species_clamp_mass[s];
}

// Exact first-order decay and ingrowth over the step.
void TransportOperator::decay(particles::FluidParticles& f, swe::SweSolver& solver, double dt) {
  transport::decay_species(f, solver.fluid_count(), species_, dt, decay_step_);
  for (std::size_t s = 0; s < species_.size(); ++s) {
    terms_[s].decayed += decay_step_.decayed[s];
    terms_[s].produced += decay_step_.produced[s];
  }
  solver.refresh_ghosts(f);
}

// kg the sources released of species s (the ledger's total when there is one species).
double TransportOperator::injected(std::size_t s) const {
  const auto& ledger = sources_.ledger();
  if (species_.size() == 1) return ledger.injected_kg;
  double kg = 0.0;
  for (std::size_t k = 0; k < sources_.size(); ++k)
    if (sources_.sources()[k].species == s) kg += ledger.per_source[k].injected_kg;
  return kg;
}

void TransportOperator::save(StateRecord& r) const {
  const auto& t = totals_;
  const std::pair<const char*, long> counts[] = {
      {"calls", t.calls},   {"explicit_substeps", t.explicit_substeps}, {"max_substeps", t.max_substeps},
      {"implicit_steps", t.implicit_steps}, {"cg_iterations", t.cg_iterations}, {"tensor_steps", t.tensor_steps},
      {"limiter_rows", t.limiter_rows}, {"quiet_rows", t.quiet_rows}};
  for (const auto& [name, value] : counts) r.integers[kPrefix + name] = {value};
  r.scalars[kPrefix + "clamp_mass"] = t.clamp_mass;
  r.scalars[kPrefix + "initial_pollutant"] = initial_pollutant_;
  if (named_species_)
    for (std::size_t s = 0; s < species_.size(); ++s) {
      const std::string p = kPrefix + "species/" + species_[s].name + "/";
      r.scalars[p + "initial"] = terms_[s].initial;
      r.scalars[p + "guard"] = terms_[s].guard;
      r.scalars[p + "decayed"] = terms_[s].decayed;
      r.scalars[p + "produced"] = terms_[s].produced;
    }
  sources_.save(r, "sources/");
}

void TransportOperator::restore(const StateRecord& r) {
  auto& t = totals_;
  t.calls = r.integer(kPrefix + "calls");
  t.explicit_substeps = r.integer(kPrefix + "explicit_substeps");
  t.max_substeps = static_cast<int>(r.integer(kPrefix + "max_substeps"));
  t.implicit_steps = r.integer(kPrefix + "implicit_steps");
  t.cg_iterations = r.integer(kPrefix + "cg_iterations");
  t.tensor_steps = r.integer(kPrefix + "tensor_steps");
  t.limiter_rows = r.integer(kPrefix + "limiter_rows");
  t.quiet_rows = r.integer(kPrefix + "quiet_rows");
  t.clamp_mass = r.scalar(kPrefix + "clamp_mass");
  initial_pollutant_ = r.scalar(kPrefix + "initial_pollutant");
  if (named_species_)
    for (std::size_t s = 0; s < species_.size(); ++s) {
      const std::string p = kPrefix + "species/" + species_[s].name + "/";
      terms_[s] = {r.scalar(p + "initial"), r.scalar(p + "guard"), r.scalar(p + "decayed"), r.scalar(p + "produced")};
    }
  sources_.restore(r, "sources/");
}

}  // namespace sphflood::integrate
