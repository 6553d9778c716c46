// Pollutant transport over a flow step: diffusion, decay and ingrowth, sources [formulation §7].
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/swe/swe_solver.hpp"
#include "sphflood/transport/decay.hpp"
#include "sphflood/transport/diffusion.hpp"
#include "sphflood/transport/diffusivity.hpp"
#include "sphflood/transport/sources.hpp"

namespace sphflood::integrate {

// What the pollutant diffusion did over the run so far.
struct TransportTotals {
  long calls = 0;              // flow steps with diffusion work
  long explicit_substeps = 0;  // explicit sub-steps, summed
  int max_substeps = 0;        // most explicit sub-steps in one flow step
  long implicit_steps = 0;     // flow steps solved by backward Euler
  long cg_iterations = 0;      // conjugate-gradient iterations, summed
  long tensor_steps = 0;       // flow steps that used the flux-corrected tensor operator
  double clamp_mass = 0.0;     // kg, round-off guard of the implicit update (mass balance term)
  // Flux-corrected sub-steps: particle sub-steps, and those the limiter skipped as quiet (C
  // uniform around the particle: the update is exactly C_i).
  long limiter_rows = 0, quiet_rows = 0;
};

// kg of species s in particles [0, n): sum_i (m_i / rho_w) C_i.
double pollutant_mass(const particles::FluidParticles& f, std::size_t n, std::size_t s);

class TransportOperator {
 public:
  // `species` empty: one conservative "pollutant" in FluidParticles::conc, and no per-species
  // checkpoint keys. Checks the species and that every source releases one of them.
  TransportOperator(transport::DiffusivityParameters diffusivity, transport::DiffusionSettings diffusion,
                    const std::vector<transport::Species>& species, std::vector<transport::Source> sources, int dim);

  // Gives the particles the arrays of species 1, 2, ... (unless they carry them already).
  void add_species_arrays(particles::FluidParticles& f) const;

  // At t = 0 on particles [0, n): records the initial masses (species 0: `initial_species0`,
  // which leaves out what spills brought) and releases the instantaneous sources due then.
  // Returns whether C changed (the ghosts then need a refresh).
  bool start(particles::FluidParticles& f, std::size_t n, double initial_species0);

  // Over the step (t - dt, t] on the new pairs [operator splitting; advection is the particle
  // motion itself]: diffusion with D at the step's end (skipped entirely when D = 0), exact decay
  // and ingrowth (only when a species decays, after diffusion: for a rate uniform in space the
  // two commute), then the sources. The ghosts are refreshed where C changed.
  void advance(particles::FluidParticles& f, swe::SweSolver& solver, double t, double dt);

  const std::vector<transport::Species>& species() const { return species_; }
  const transport::DiffusionStats& last_diffusion_stats() const { return stats_; }
  const TransportTotals& totals() const { return totals_; }
  const transport::SourceLedger& source_ledger() const { return sources_.ledger(); }

  // The terms of species s's balance (kg) that transport owns.
  double initial_mass(std::size_t s) const { return s == 0 ? initial_pollutant_ : terms_[s].initial; }
  double injected(std::size_t s) const;
  double guard(std::size_t s) const { return s == 0 ? totals_.clamp_mass : terms_[s].guard; }
  double decayed(std::size_t s) const { return terms_[s].decayed; }
  double produced(std::size_t s) const { return terms_[s].produced; }

  // Checkpoint under "simulation/transport/" and "sources/"; restore() needs the same sources.
  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

 private:
  void diffuse(particles::FluidParticles& f, swe::SweSolver& solver, double dt);
  void decay(particles::FluidParticles& f, swe::SweSolver& solver, double dt);

  transport::DiffusivityParameters diffusivity_parameters_;
  transport::Diffusion diffusion_;
  int dim_;
  std::vector<transport::Species> species_;
  bool named_species_;  // the run named its species ([[pollutant]]): per-species checkpoint keys
  bool decays_;         // some species decays: the decay step runs
  transport::SourceSet sources_;
  transport::DiffusivityField diffusivity_;
  transport::DiffusionStats stats_;
  TransportTotals totals_;
  transport::DecayStep decay_step_;
  double initial_pollutant_ = 0.0;  // kg of species 0 at t = 0 before any source
  // Per species: its initial mass and guard (species 0 keeps these above), decay and ingrowth.
  struct SpeciesTerms {
    double initial = 0.0, guard = 0.0, decayed = 0.0, produced = 0.0;
  };
  std::vector<SpeciesTerms> terms_;
};

}  // namespace sphflood::integrate
