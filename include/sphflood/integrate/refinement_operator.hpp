// Particle splitting and merging in the time loop, with where daughters may be placed [formulation §6].
#pragma once

#include <optional>
#include <span>
#include <utility>
#include <vector>

#include "sphflood/boundaries/mirror_walls.hpp"
#include "sphflood/boundaries/periodic.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/core/state_record.hpp"
#include "sphflood/boundaries/buffer_zone.hpp"
#include "sphflood/integrate/particle_removal.hpp"
#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/refine/refinement.hpp"

namespace sphflood::integrate {

// Where daughters may land: inside the wall box and the domain box, clear of virtual walls and
// of the open-boundary buffers. The walls and zones pointed to must outlive the operator.
struct PlacementLimits {
  boundaries::MirrorWalls walls;
  DomainBox domain;
  const boundaries::VirtualWalls* virtual_walls = nullptr;
  const std::vector<boundaries::BufferZone>* buffer_zones = nullptr;
  boundaries::PeriodicBox periodic;
};

class RefinementOperator {
 public:
  RefinementOperator(refine::RefinementSettings settings, int dim, PlacementLimits limits);

  bool enabled() const { return settings_.enabled; }
  const refine::RefinementSettings& settings() const { return settings_; }
  // Sets the reference resolution from the largest initial particle area `area` (m^2): h_ref =
  // kappa sqrt(area), of which §6.1's split threshold is a multiple.
  void start(double area);

  // Merges, then splits, on the fluid rows (ghosts stripped) after the drift; daughters across a
  // periodic side re-enter through the other one. Returns whether any particle changed.
  bool apply(particles::FluidParticles& f);
  // The rows the last apply() made or changed (refine::Refiner::changed_rows), empty when disabled.
  std::span<const std::uint8_t> changed_rows() const {
    return refiner_ ? refiner_->changed_rows() : std::span<const std::uint8_t>();
  }

  // Splits and merges since the start of the run, and since the last take_counts() (which
  // resets that second count: one call per output interval).
  const refine::RefinementCounts& totals() const { return total_; }
  refine::RefinementCounts take_counts() { return std::exchange(pending_, {}); }

  // Checkpoint under "simulation/refinement/" (nothing when disabled).
  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

 private:
  bool can_place_daughters(double x, double y, double r) const;
  double mirror_wall_gap(double x, double y) const;

  refine::RefinementSettings settings_;
  int dim_;
  PlacementLimits limits_;
  std::optional<refine::Refiner> refiner_;
  refine::RefinementCounts total_, pending_;
};

}  // namespace sphflood::integrate
