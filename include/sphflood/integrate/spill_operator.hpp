// The spills of a run: liquid sources that bring their own water and pollutant as new particles.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "sphflood/boundaries/spill.hpp"
#include "sphflood/core/state_record.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::integrate {

class SpillOperator {
 public:
  explicit SpillOperator(std::vector<boundaries::Spill> spills) : spills_(std::move(spills)) {}

  bool empty() const { return spills_.empty(); }
  // In the order of SimulationConfig::spills, with their ledgers.
  const std::vector<boundaries::Spill>& spills() const { return spills_; }

  // The liquid the spills owe by time t as new (or grown) fluid particles on the fluid rows
  // (ghosts stripped), with Manning n `manning` where no bed gives one; `settle` releases all
  // of it (see boundaries::Spill). Returns whether any came.
  bool release(particles::FluidParticles& f, double t, bool settle, std::optional<double> manning);
  // Whether a spill has liquid still to release after t (the domain may be dry until then).
  bool pending(double t) const;
  // Whether any spill releases after t = 0 (water yet to come may stand above the initial head).
  bool releases_later() const;

  double largest_smoothing_length() const;  // m, h0 of the spills' particles
  double largest_particle_area() const;     // m^2, m / rho0 of the spills' particles
  double pollutant_in() const;              // kg brought in so far
  double cfl_time_scale(double t) const;    // of the particles still to come (infinite for none)

  // Checkpoint under "simulation/spills/<k>/"; restore() needs the same spills.
  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

 private:
  std::vector<boundaries::Spill> spills_;
};

}  // namespace sphflood::integrate
