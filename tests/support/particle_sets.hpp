// Particle sets for the solver tests: water on a square lattice (2-D) or a line (1-D) with
// lattice-sum masses, and uniformly random point clouds (x, y, h) for the neighbour search.
#pragma once

#include <cstddef>
#include <functional>
#include <random>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::testing {

// A field over local (x, y) in m; on a line y is 0.
using PointField = std::function<double(double x, double y)>;

// Water on a lattice of spacing dx whose nodes are x_lo + dx/2, x_lo + 3 dx/2, ... below x_hi
// (y the same; a line uses x only). Each node holds a particle of depth d = depth(x, y) (1 m
// when empty), concentration conc(x, y) (0 when empty) and velocity (u, v).
struct Lattice {
  double dx = 1.0;
  double x_lo = 0.0, x_hi = 1.0;
  double y_lo = 0.0, y_hi = 1.0;
  PointField depth{};
  PointField conc{};
  double u = 0.0, v = 0.0;
  double kappa = 1.2;
};

namespace detail {
// The mass is evaluated as rho_w d dx dx / S left to right, as the tests wrote it by hand.
inline void add_node(particles::FluidParticles& f, const Lattice& l, int dim, double x, double y, double s) {
  const double d = l.depth ? l.depth(x, y) : 1.0;
  const double m = dim == 2 ? kWaterDensity * d * l.dx * l.dx / s : kWaterDensity * d * l.dx / s;
  f.add(x, y, m, kWaterDensity * d, l.kappa * l.dx, l.conc ? l.conc(x, y) : 0.0);
  f.u.back() = l.u;
  f.v.back() = l.v;
}
}  // namespace detail

// Appends the 2-D lattice to `f`, x-major: m_i = rho_w d_i dx^2 / S_2(kappa), rho0_i = rho_w d_i,
// h_i = kappa dx (formulation §1.1: the summation density of the lattice is rho_w d).
inline void add_square_lattice(particles::FluidParticles& f, const Lattice& l) {
  const double s = kernels::lattice_sum<2>(l.kappa);
  for (double x = l.x_lo + 0.5 * l.dx; x < l.x_hi; x += l.dx)
    for (double y = l.y_lo + 0.5 * l.dx; y < l.y_hi; y += l.dx) detail::add_node(f, l, 2, x, y, s);
}

inline particles::FluidParticles square_lattice(const Lattice& l) {
  particles::FluidParticles f;
  add_square_lattice(f, l);
  return f;
}

// The 1-D lattice on y = 0: m_i = rho_w d_i dx / S_1(kappa), rho0_i = rho_w d_i, h_i = kappa dx.
inline particles::FluidParticles line_lattice(const Lattice& l) {
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<1>(l.kappa);
  for (double x = l.x_lo + 0.5 * l.dx; x < l.x_hi; x += l.dx) detail::add_node(f, l, 1, x, 0.0, s);
  return f;
}

// Positions and smoothing lengths only, as the neighbour search takes them.
struct PointSet {
  std::vector<double> x, y, h;  // y empty in 1-D
  int dim = 2;
};

// n points uniform on [lo, hi)^2 with h uniform on [h_lo, h_hi), from std::mt19937_64(seed).
inline PointSet random_point_set(std::size_t n, double lo, double hi, double h_lo, double h_hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(lo, hi), len(h_lo, h_hi);
  PointSet s;
  for (std::size_t i = 0; i < n; ++i) {
    s.x.push_back(pos(rng));
    s.y.push_back(pos(rng));
    s.h.push_back(len(rng));
  }
  return s;
}

}  // namespace sphflood::testing
