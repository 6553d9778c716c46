// The leapfrog kick and drift with implicit Manning friction, one pass over the particles.
#include "sphflood/integrate/leapfrog.hpp"

#include "sphflood/integrate/manning_friction.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::integrate {

void kick_and_drift(particles::FluidParticles& f, std::size_t n, const LeapfrogStep& step) {
  const double dt = step.dt, kick = 0.5 * (step.dt + step.dt_prev), depth_min = step.friction_depth_min;
  const bool two_d = step.dim == 2;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double c = manning_coefficient(f.manning[i], f.depth[i], depth_min);
    double u = f.u[i] + f.ax[i] * kick;
    double v = two_d ? f.v[i] + f.ay[i] * kick : 0.0;
    apply_implicit_friction(c, kick, u, v);
    f.u[i] = u;
    f.v[i] = v;
    double u_full = u + 0.5 * dt * f.ax[i];
    double v_full = two_d ? v + 0.5 * dt * f.ay[i] : 0.0;
    apply_implicit_friction(c, 0.5 * dt, u_full, v_full);
    f.u_full[i] = u_full;
    f.v_full[i] = v_full;
    f.x[i] += dt * u;
    if (two_d) f.y[i] += dt * v;
  }
}

}  // namespace sphflood::integrate
