// Wall reflection: a particle found behind a wall after the drift is put back across it.
#pragma once

#include <cstddef>

#include "sphflood/boundaries/mirror_walls.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::integrate {

// The ghosts repel particles from a wall but cannot stop every particle of a violent impact
// within one step. A particle of [0, n) past a side of the mirror-wall box is mirrored back
// across it with its normal velocity (both leapfrog velocities) reversed.
void reflect_at_mirror_walls(particles::FluidParticles& f, std::size_t n, const boundaries::MirrorWalls& walls, int dim);

// The same for walls along polylines: a particle behind the face of a virtual particle near it
// (half a spacing either side along the wall, within h0 of the face) is reflected across that
// face, its inward normal velocity reversed; at most twice, for a corner. `solver` knows a lower
// bound of each particle's distance to the walls, which skips the search for most particles.
void reflect_through_virtual_walls(particles::FluidParticles& f, std::size_t n, const boundaries::VirtualWalls& walls,
                                   const swe::SweSolver& solver);

}  // namespace sphflood::integrate
