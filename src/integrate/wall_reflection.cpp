// Wall reflection of particles that crossed a mirror-box side or a virtual-wall face.
#include "sphflood/integrate/wall_reflection.hpp"

#include <algorithm>
#include <limits>

#include "sphflood/core/types.hpp"

namespace sphflood::integrate {

void reflect_at_mirror_walls(particles::FluidParticles& f, std::size_t n, const boundaries::MirrorWalls& w, int dim) {
  if (!w.any()) return;
  const bool two_d = dim == 2;
  // A side not set is NaN, and NaN == NaN is false.
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    if (w.x_min == w.x_min && f.x[i] < w.x_min) f.x[i] = 2 * w.x_min - f.x[i], f.u[i] = -f.u[i], f.u_full[i] = -f.u_full[i];
    if (w.x_max == w.x_max && f.x[i] > w.x_max) f.x[i] = 2 * w.x_max - f.x[i], f.u[i] = -f.u[i], f.u_full[i] = -f.u_full[i];
    if (two_d && w.y_min == w.y_min && f.y[i] < w.y_min) f.y[i] = 2 * w.y_min - f.y[i], f.v[i] = -f.v[i], f.v_full[i] = -f.v_full[i];
    if (two_d && w.y_max == w.y_max && f.y[i] > w.y_max) f.y[i] = 2 * w.y_max - f.y[i], f.v[i] = -f.v[i], f.v_full[i] = -f.v_full[i];
  }
}

namespace {

// w <- w - 2 (w.n) n where w points into the wall (w.n < 0).
void reverse_inward_normal(const Vec2& normal, double& u, double& v) {
  const Vec2 w(u, v);
  const double wn = w.dot(normal);
  if (wn < 0.0) {
    const Vec2 out = w - 2.0 * wn * normal;
    u = out.x();
    v = out.y();
  }
}

}  // namespace

void reflect_through_virtual_walls(particles::FluidParticles& f, std::size_t n, const boundaries::VirtualWalls& walls,
                                   const swe::SweSolver& solver) {
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    // Up to two reflections: a particle that ran into a corner can be behind two faces.
    for (int pass = 0; pass < 2; ++pass) {
      const Vec2 p(f.x[i], f.y[i]);
      // A particle moves at most CFL min(h, h_b) per step, so it can only be a little behind a
      // face it crossed: faces more than h0 away are not its business (docs/architecture.md,
      // robustness on real terrain).
      const double reach = std::max(std::min(2.0 * f.h[i], 2.0 * f.h0[i]), 1e-12);
      // No virtual particle within reach (most particles): nothing to search. The margin covers
      // the rounding of the bound.
      if (solver.wall_distance_at_least(i, p.x(), p.y()) > reach * (1.0 + 1e-9)) break;
      // The face the particle is behind, closest to it along the normal.
      double best = -std::numeric_limits<double>::infinity();
      const boundaries::VirtualParticle* face = nullptr;
      walls.for_each_within(p, reach, [&](std::size_t k) {
        const auto& vp = walls[k];
        if (vp.corner_extension) return;
        const Vec2 r = p - vp.x;
        const double behind = r.dot(vp.n);
        if (behind >= 0.0 || behind < -f.h0[i]) return;
        const double lateral = (r - behind * vp.n).norm();
        if (lateral <= 0.75 * vp.dx && behind > best) best = behind, face = &vp;
      });
      if (!face) break;
      const Vec2 q = p - 2.0 * best * face->n;
      f.x[i] = q.x();
      f.y[i] = q.y();
      reverse_inward_normal(face->n, f.u[i], f.v[i]);
      reverse_inward_normal(face->n, f.u_full[i], f.v_full[i]);
    }
  }
}

}  // namespace sphflood::integrate
