// Simulation: the one time loop (leapfrog under the CFL limit, its operators in turn) used by every case.
#pragma once

#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "sphflood/boundaries/buffer_zone.hpp"
#include "sphflood/boundaries/open_boundary.hpp"
#include "sphflood/boundaries/spill.hpp"
#include "sphflood/core/state_record.hpp"
#include "sphflood/integrate/open_boundary_operator.hpp"
#include "sphflood/integrate/particle_removal.hpp"
#include "sphflood/integrate/refinement_operator.hpp"
#include "sphflood/integrate/spill_operator.hpp"
#include "sphflood/integrate/stability_watch.hpp"
#include "sphflood/integrate/transport_operator.hpp"
#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/refine/density_fit.hpp"
#include "sphflood/refine/refinement.hpp"
#include "sphflood/swe/swe_solver.hpp"
#include "sphflood/transport/decay.hpp"
#include "sphflood/transport/diffusion.hpp"
#include "sphflood/transport/sources.hpp"

namespace sphflood::integrate {

struct SimulationConfig {
  swe::SweParameters swe;
  boundaries::MirrorWalls walls;
  // Periodic axes (none by default): particles leaving through one side re-enter through the
  // other and see their neighbours across it. An axis is either periodic or walled.
  boundaries::PeriodicBox periodic;
  double cfl = 0.2;          // Courant number [formulation §5: 0.2-0.4 in the reference cases]
  double dt_max = 10.0;      // s
  int reorder_every = 20;    // steps between reorderings of the particles by cell
  // Particles leaving this box are removed (and counted).
  double x_lo = -std::numeric_limits<double>::infinity();
  double x_hi = std::numeric_limits<double>::infinity();
  double y_lo = -std::numeric_limits<double>::infinity();
  double y_hi = std::numeric_limits<double>::infinity();
  double manning = 0.0;      // s m^-1/3, used when there is no bed sampler
  // Adjust the particle masses once at the start so that the SPH depth of every particle
  // equals its requested initial depth rho0 / rho_w (to 1e-12): a still surface then starts
  // exactly flat instead of carrying the O(h^2) smoothing error of the summation density.
  bool calibrate_masses = true;
  // Walls along polylines (modified virtual boundary particles); null for none. Must outlive
  // the Simulation.
  const boundaries::VirtualWalls* virtual_walls = nullptr;
  // Pollutant diffusion: the coefficient model (model none, or a zero D, skips all diffusion
  // work) and the operator and stepping (diffusion.dim is taken from swe.dim).
  transport::DiffusivityParameters diffusivity;
  transport::DiffusionSettings diffusion;
  // Pollutant sources (instantaneous and continuous), in local coordinates.
  std::vector<transport::Source> sources;
  // The pollutant species ([[pollutant]] tables) with their decay; empty: one conservative
  // pollutant in `conc`, exactly as without species. Species s >= 1 get their own arrays
  // (added by the Simulation unless the particles already carry them); sources name theirs by
  // index; open-boundary inflow and spills carry species 0.
  std::vector<transport::Species> species;
  // Open boundaries (inflow/outflow lines with buffer zones, formulation §4.2); none by
  // default, and then no buffer work at all. Their buffer particles have the fluid's spacing:
  // `open_boundary_spacing` (m), or 0 to take the median h0 / 1.2 of the initial particles.
  std::vector<boundaries::OpenBoundary> open_boundaries;
  double open_boundary_spacing = 0.0;
  // The subcritical inflow invariant; kOriginalCode only to show SWE-SPHysics' mistake.
  boundaries::SubcriticalInvariant open_boundary_invariant = boundaries::SubcriticalInvariant::kCharacteristic;
  // Particle splitting and merging (formulation §6, 2-D only); disabled by default, and then
  // not a single extra operation. Applied once per step after the drift, before the neighbour
  // search, so the new particles enter that step's density solve and forces like any other.
  refine::RefinementSettings refinement;
  // Spills that bring their own liquid (water carrying C0 from a disc); none by default, and then
  // no spill work at all. New particles join after the drift, like the daughters of a split.
  std::vector<boundaries::Spill> spills;
};

// The pollutant mass balance of the run (kg): initial + injected + guard = in domain + removed.
struct PollutantBalance {
  double initial = 0.0;    // in the particles at t = 0 before any source
  double injected = 0.0;   // by the sources (the t = 0 releases included)
  double not_injected = 0.0;  // continuous sources that found no water (reported, not in the sum)
  double guard = 0.0;      // round-off guard of the implicit diffusion (TransportTotals::clamp_mass)
  double in_domain = 0.0;  // in the fluid particles now
  double removed = 0.0;    // carried out by particles that left the domain
  double boundary_in = 0.0;   // carried in through open boundaries
  double boundary_out = 0.0;  // carried out through open boundaries
  double spilled = 0.0;       // carried in by the liquid of spills
  double decayed = 0.0;       // lost by the species' own first-order decay
  double produced = 0.0;      // formed by the decay of its parent species
  // (in + out + decayed - initial - injected - guard - produced), boundary and spill terms
  // included, over max(initial + injected + boundary_in + spilled + produced, tiny): closes to
  // round-off.
  double relative_residual() const;
};

// Wall-clock seconds of the time loop by phase, from the solver's timers and the loop's own
// (`sphflood bench`). Transport is the pollutant diffusion and the sources; bookkeeping the rest
// of step(): kick and drift with friction, walls, removals with bed sampling, stability check.
struct PhaseTimes {
  double neighbours = 0.0, density = 0.0, forces = 0.0, transport = 0.0, bookkeeping = 0.0;
  double total() const { return neighbours + density + forces + transport + bookkeeping; }
};

// The time loop of formulation §5. step() calls the operators in the order of the method; each
// operator (leapfrog, wall_reflection, open_boundary_operator, refinement_operator,
// spill_operator, particle_removal, transport_operator, stability_watch) owns its state and its
// checkpoint keys, and the Simulation owns the particles, the clock and the solver.
class Simulation {
 public:
  // `particles` holds fluid particles only, with x, y, mass, rho0 (= rho initial guess), h0,
  // velocities and C set; `bed` may be null (flat frictionless or constant-n bed).
  Simulation(particles::FluidParticles particles, SimulationConfig config,
             const terrain::BedSampler* bed = nullptr, const terrain::BedLine* line = nullptr);

  // Continues a run from a checkpoint written by save(): `config`, `bed` and `line` must be the
  // ones of the original run. The restored run continues bit for bit as the original would have
  // (same steps, same particle order, same results).
  static Simulation restore(const StateRecord& state, SimulationConfig config,
                            const terrain::BedSampler* bed = nullptr,
                            const terrain::BedLine* line = nullptr);
  // The complete state at the current step boundary, under "simulation/" and "sources/".
  void save(StateRecord& state) const;

  // Advances until time() == t_end exactly (the last step is shortened to land on it).
  void advance(double t_end);
  // One step of the time loop, shortened if needed so as not to pass t_end (for observers that
  // check every step).
  void advance_step(double t_end) {
    if (t_ < t_end) step(t_end);
  }

  double time() const { return t_; }
  long steps() const { return steps_; }
  double last_dt() const { return dt_prev_; }
  std::size_t fluid_count() const { return solver_.fluid_count(); }
  // Fluid particles are entries [0, fluid_count()); later entries are wall ghosts.
  const particles::FluidParticles& particles() const { return f_; }
  double water_mass() const;      // kg, fluid particles in the domain
  // kg, sum_i (m_i / rho_w) C_i over the fluid particles, of species s.
  double pollutant_mass(std::size_t s = 0) const;
  // The run's species (one "pollutant" without decay when the config named none).
  const std::vector<transport::Species>& species() const { return transport_.species(); }
  const transport::DiffusionStats& last_diffusion_stats() const { return transport_.last_diffusion_stats(); }
  const TransportTotals& transport_totals() const { return transport_.totals(); }
  // The closed-domain energy-head bound of the stability watch, and the largest excess over it
  // before the allowance, so a summary can state how near the run came.
  using HeadBound = integrate::HeadBound;
  const HeadBound& head_bound() const { return watch_.head_bound(); }
  double largest_head_excess() const { return watch_.largest_head_excess(); }
  // The balance of species s (0: the pollutant of a run without species).
  PollutantBalance pollutant_balance(std::size_t s = 0) const;
  const transport::SourceLedger& source_ledger() const { return transport_.source_ledger(); }
  const Removals& removals() const { return removal_.totals(); }
  const swe::DensityStats& last_density_stats() const { return density_stats_; }
  // The open boundaries' buffer zones, in the order of SimulationConfig::open_boundaries, with
  // their ledgers (water and pollutant through each line, regimes).
  const std::vector<boundaries::BufferZone>& open_boundaries() const { return open_.zones(); }
  // The spills, in the order of SimulationConfig::spills, with their ledgers (water and pollutant in).
  const std::vector<boundaries::Spill>& spills() const { return spills_.spills(); }
  // Splits and merges since the start of the run, and since the last call of
  // take_refinement_counts() (which resets that second count: one call per output interval).
  const refine::RefinementCounts& refinement_totals() const { return refinement_.totals(); }
  refine::RefinementCounts take_refinement_counts() { return refinement_.take_counts(); }
  // Phase times of the steps since construction or the last reset_phase_times().
  PhaseTimes phase_times() const;
  void reset_phase_times();

 private:
  struct RestoreTag {};
  Simulation(RestoreTag, const StateRecord& state, SimulationConfig config,
             const terrain::BedSampler* bed, const terrain::BedLine* line);
  Simulation(SimulationConfig& config, const terrain::BedSampler* bed, const terrain::BedLine* line);
  void connect_solver();
  void calibrate_masses();
  void solve_density();
  void step(double t_end);
  double next_dt(double t_end) const;
  void reflect_at_walls(std::size_t n);
  void exchange_open_boundaries();
  // Whether a step's refinement changed any particle, and whether the density fit followed.
  struct Refinement {
    bool changed = false, fitted = false;
  };
  Refinement refine_particles(double dt);
  bool fit_refined_density(double dt);
  void fit_rounds(std::span<const double> target, std::span<const std::uint8_t> roles,
                  const std::function<refine::PairView()>& view);
  bool release_spills(bool settle);
  void remove_particles();
  void update_density(double dt, bool new_particles, bool predicted);
  void update_buffer_states();
  double stable_dt() const;
  std::optional<double> manning_of_new_particles() const;
  StepPlace place() const { return {t_, steps_}; }

  particles::FluidParticles f_;
  SimulationConfig config_;
  const terrain::BedSampler* bed_;
  const terrain::BedLine* line_;
  swe::SweSolver solver_;
  // The clock: t^n, dt^(n-1), the first step (the collapse test's scale), steps taken.
  double t_ = 0.0, dt_prev_ = 0.0, dt_initial_ = 0.0;
  long steps_ = 0;
  double reference_h_ = 0.0;  // largest initial h (eta of Pi_ij)
  swe::DensityStats density_stats_;
  // The operators, in the order step() calls them.
  OpenBoundaryOperator open_;
  RefinementOperator refinement_;
  SpillOperator spills_;
  ParticleRemoval removal_;
  TransportOperator transport_;
  StabilityWatch watch_;
  double step_seconds_ = 0.0, transport_seconds_ = 0.0;  // phase_times()
};

}  // namespace sphflood::integrate
