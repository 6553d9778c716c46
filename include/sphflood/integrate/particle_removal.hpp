// Particle removal: water that leaves the domain box or the bed, or spreads too thin, and its tally.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::integrate {

// Water that left the domain: particle count and mass, by reason.
struct Removals {
  std::size_t outside_domain = 0, outside_bed = 0, h_too_large = 0;
  double mass = 0.0;       // kg of water
  double pollutant = 0.0;  // kg of pollutant (species 0) they carried
  std::size_t count() const { return outside_domain + outside_bed + h_too_large; }
};

// Particles leaving this box are removed (a side at infinity is open).
struct DomainBox {
  double x_lo = -std::numeric_limits<double>::infinity(), x_hi = std::numeric_limits<double>::infinity();
  double y_lo = -std::numeric_limits<double>::infinity(), y_hi = std::numeric_limits<double>::infinity();
};

class ParticleRemoval {
 public:
  // `species` names the species s >= 1 whose removed mass is kept apart (their checkpoint keys).
  ParticleRemoval(DomainBox box, double h_removal_factor, int dim, std::vector<std::string> species = {});

  // Removes from the fluid rows (ghosts stripped), keeping the order of the others, the particles
  // outside the box (in 1-D along x only), off the bed cloud (`outside_bed[i] != 0`) or with
  // h > h_removal_factor h0 [formulation §2.6], and counts them with their water and pollutant.
  void apply(particles::FluidParticles& f, const std::vector<std::uint8_t>& outside_bed);

  const Removals& totals() const { return removed_; }
  // kg of species s carried out (s = 0: totals().pollutant).
  double pollutant(std::size_t s) const { return s == 0 ? removed_.pollutant : species_removed_[s - 1]; }

  // Checkpoint under "simulation/removal/".
  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

 private:
  bool outside(const particles::FluidParticles& f, std::size_t i) const;

  DomainBox box_;
  double h_factor_;
  int dim_;
  std::vector<std::string> species_;  // s >= 1
  Removals removed_;
  std::vector<double> species_removed_;  // kg, species s >= 1 at s - 1
  std::vector<std::uint8_t> keep_;       // work array, reused
};

}  // namespace sphflood::integrate
