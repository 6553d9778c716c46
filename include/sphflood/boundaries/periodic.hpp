// Periodic boundaries in x and/or y: the box, its validation, and the wrap of positions.
#pragma once

#include <cstddef>

#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::boundaries {

// A periodic axis identifies x = x_lo with x = x_hi (period L_x = x_hi - x_lo), likewise y.
// Particles that leave through one side re-enter through the other (`wrap`), and a particle
// within reach of a periodic side sees the particles near the opposite side through periodic
// ghost images, translated by +-L with their state copied unchanged (swe::SweSolver). A
// periodic axis has no walls. The bed is not wrapped: a periodic run should use a flat or
// periodic bed (ghost images carry their source's bed elevation).
struct PeriodicBox {
  bool x = false, y = false;  // which axes are periodic (y is ignored in 1-D runs)
  double x_lo = 0.0, x_hi = 0.0;  // m, used only when x is periodic
  double y_lo = 0.0, y_hi = 0.0;  // m, used only when y is periodic

  bool any() const { return x || y; }
  double length_x() const { return x_hi - x_lo; }
  double length_y() const { return y_hi - y_lo; }
  // Throws InputError unless hi > lo (both finite) on every periodic axis.
  void validate() const;
};

// Maps every fluid row i < n_fluid back into the box along the periodic axes:
// x <- x_lo + (x - x_lo) mod L_x, so that x_lo <= x < x_hi (the same for y when dim == 2).
// Velocities and every other quantity are unchanged. A particle already inside is not
// touched (bit for bit), so calling it on a state that has not crossed a side is a no-op.
void wrap(const PeriodicBox& box, particles::FluidParticles& f, std::size_t n_fluid, int dim);

}  // namespace sphflood::boundaries
