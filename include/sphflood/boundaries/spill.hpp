// A spill that brings its own liquid: water carrying C0 released on a disc, a volume at one time
// or a rate over a window, as new fluid particles on the run's lattice.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::boundaries {

// What a spill releases, in the run's local frame.
struct SpillRelease {
  std::string name;
  Vec2 centre{0.0, 0.0};  // m, local
  double radius = 0.0;    // m
  double volume = 0.0;    // m^3 released at `start` (a volume spill); 0 for a rate spill
  double rate = 0.0;      // m^3/s over [start, start + duration] (a rate spill); 0 for a volume spill
  double start = 0.0;     // s
  double duration = 0.0;  // s, of a rate spill
  double c0 = 0.0;        // kg/m^3 of pollutant in the liquid

  bool is_rate() const { return rate > 0.0; }
  double end() const { return is_rate() ? start + duration : start; }
  double total() const { return is_rate() ? rate * duration : volume; }
  // The volume the spill has released by time t (m^3): V from `start` on, or Q min(t - start, T).
  double owed_by(double t) const;
};

// What a spill has put into the domain so far, from the particle masses it made or grew.
struct SpillLedger {
  double volume_in = 0.0;     // m^3 of water
  double pollutant_in = 0.0;  // kg, sum of the added water's m / rho_w C0
  std::int64_t particles_in = 0;
  double grown_volume = 0.0;  // m^3 of volume_in given to particles already there (settling)
};

// The particles of one spill. They sit on `slots`: the points of the run's lattice (spacing s)
// inside the disc over valid terrain, nearest the centre first. A slot is free when no fluid
// particle lies within 0.7 s of it: a particle on its own slot blocks it, its lattice neighbours
// at s do not, so a new particle never lands on top of another.
//
// A volume spill puts V on every free slot at once (equal masses, summing to rho_w V). A rate
// spill makes particles of the reference volume v = d_ref s^2 / S (S = kernels::lattice_sum<2>,
// d_ref the critical depth of the discharge Q / (2 pi R) leaving the disc's rim) on free slots as
// the released volume Q t allows. Where the disc is under water (more whole particles owed than
// free slots) the rest goes into the water there: it is added to the particles inside the disc in
// proportion to their mass. What is owed short of a whole particle is settled the same way at the
// steps the caller asks (output times, the end of the release), or as one particle on a free slot
// when the disc is empty. The domain then holds exactly the released volume at those times.
class Spill {
 public:
  Spill(SpillRelease release, std::vector<Vec2> slots, double spacing, double kappa);

  const SpillRelease& release() const { return r_; }
  const SpillLedger& ledger() const { return ledger_; }
  std::size_t slot_count() const { return slots_.size(); }
  double reference_depth() const { return d_ref_; }  // m
  double particle_volume() const { return v_ref_; }  // m^3 of a rate spill's particle
  double smoothing_length() const { return kappa_ * spacing_; }                 // h0 of its particles, m
  double particle_area() const { return spacing_ * spacing_ / lattice_sum_; }  // m / rho0 of its particles, m^2
  // Whether everything owed up to time t is already in the domain.
  bool settled(double t) const;
  // h / sqrt(g d_ref) of the particles it is about to make (inf once the release is over): the
  // CFL scale of water that does not exist yet.
  double cfl_time_scale(double t) const;

  // Adds to `f` (fluid rows only, no ghosts) the liquid owed by time t; with `settle`, and always
  // from the end of the release on, everything owed, else whole particles only. Returns whether a
  // particle was added or grown.
  bool release_until(particles::FluidParticles& f, double t, bool settle);

  void save(StateRecord& r, const std::string& prefix) const;
  void restore(const StateRecord& r, const std::string& prefix);

 private:
  std::vector<std::size_t> free_slots(const particles::FluidParticles& f) const;
  void add_particle(particles::FluidParticles& f, const Vec2& at, double volume);
  void grow_inside(particles::FluidParticles& f, double volume);

  SpillRelease r_;
  std::vector<Vec2> slots_;
  double spacing_, kappa_, lattice_sum_;
  double d_ref_ = 0.0, v_ref_ = 0.0;
  SpillLedger ledger_;
};

// The points x_ll + (i + 1/2) s, y_ll + (j + 1/2) s of the run's lattice (the one
// setup::seed_particles uses, `lower_left` its corner) inside the closed disc for which
// `valid(point)` holds, nearest the centre first (ties by row, then column).
std::vector<Vec2> disc_slots(const Vec2& lower_left, double spacing, const Vec2& centre, double radius,
                             const std::function<bool(const Vec2&)>& valid);

}  // namespace sphflood::boundaries
