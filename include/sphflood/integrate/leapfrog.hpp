// The leapfrog kick and drift of formulation §5, with Manning friction implicit in each kick.
#pragma once

#include <cstddef>

#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::integrate {

struct LeapfrogStep {
  double dt = 0.0;       // s, dt^n
  double dt_prev = 0.0;  // s, dt^(n-1)
  int dim = 2;
  double friction_depth_min = 0.001;  // m, the depth floor of the friction coefficient
};

// Kick and drift of particles [0, n) [formulation §5, steps 4 and 6]:
//   v^(n+1/2) = v^(n-1/2) + a^n (dt^n + dt^(n-1)) / 2,   v^(n+1) ~ v^(n+1/2) + a^n dt^n / 2,
// each velocity followed by the implicit friction over its own interval, then
//   x^(n+1) = x^n + dt^n v^(n+1/2).
void kick_and_drift(particles::FluidParticles& f, std::size_t n, const LeapfrogStep& step);

}  // namespace sphflood::integrate
