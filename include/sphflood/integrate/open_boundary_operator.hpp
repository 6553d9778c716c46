// The open boundaries of a run: buffer zones set up, moved, exchanged and updated [formulation §4.2].
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sphflood/boundaries/buffer_zone.hpp"
#include "sphflood/boundaries/open_boundary.hpp"
#include "sphflood/core/state_record.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::integrate {

class OpenBoundaryOperator {
 public:
  // `species` names the species s >= 1 whose outflow is kept apart (the zones count species 0).
  OpenBoundaryOperator(std::vector<boundaries::OpenBoundary> lines, boundaries::SubcriticalInvariant invariant,
                       double kappa, int dim, std::vector<std::string> species = {});

  bool empty() const { return lines_.empty(); }
  // The buffer zones, in the order of the lines, with their ledgers. They stay where they are
  // when the operator moves (the solver keeps a pointer to them).
  const std::vector<boundaries::BufferZone>& zones() const { return *zones_; }
  double spacing() const { return spacing_; }  // m, of the buffer lattice
  double smoothing_length() const { return kappa_ * spacing_; }  // h of the buffer particles
  // Whether every line is a free outflow, through which no water enters (or there is none).
  bool free_outflow_only() const;

  // Builds the zones at t = 0 beside the initial water `f`: buffer spacing `spacing` (m), or 0
  // for the fluid's, median h0 / kappa; each line starts from the mean depth of the water near
  // it (initial_line_depth).
  void start(const particles::FluidParticles& f, double spacing);

  // Refuses (InputError) a hydrograph that ends before t_end, once per new t_end.
  void check_data_until(double t, double t_end);
  // Buffer particles move along the normal with their velocity [§4.2, §5 step 5].
  void move(double dt);
  // Buffer/fluid exchange on the fluid rows (ghosts stripped) after the drift: buffer particles
  // that crossed into the domain join the fluid (with Manning n `manning` where no bed gives
  // one), fluid particles in a buffer strip leave it, counted in the ledgers.
  void exchange(particles::FluidParticles& f, std::optional<double> manning);
  // Buffer states from the new fluid depths and velocities (Riemann invariants).
  void update_states(const particles::FluidParticles& f, std::size_t n_fluid, double t);
  // The CFL time scale of the buffer particles that will enter the fluid (infinite for none).
  double cfl_time_scale() const;

  // kg of species s carried out (s = 0: the zones' own ledgers).
  double species_out(std::size_t s) const { return species_out_[s - 1]; }

  // Checkpoint under "simulation/open_boundaries/"; restore() needs the same lines.
  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

 private:
  struct LineStart {
    double depth;  // m
    bool wet;      // initial water within 2 h of the line
  };
  LineStart initial_line_depth(const particles::FluidParticles& f, const boundaries::OpenBoundary& b, double h,
                               double fallback) const;

  std::vector<boundaries::OpenBoundary> lines_;
  boundaries::SubcriticalInvariant invariant_;
  double kappa_;
  int dim_;
  std::vector<std::string> species_;  // s >= 1
  std::unique_ptr<std::vector<boundaries::BufferZone>> zones_ = std::make_unique<std::vector<boundaries::BufferZone>>();
  double spacing_ = 0.0;               // m
  double covered_until_ = -1.0;        // boundary data checked up to this time
  std::vector<double> species_out_;    // kg, species s >= 1 at s - 1
  std::vector<std::uint8_t> keep_;     // work array, reused
};

}  // namespace sphflood::integrate
