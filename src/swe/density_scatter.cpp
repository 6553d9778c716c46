// The scatter density for particles of unequal smoothing length (after splitting) [formulation §1.4, §6.1].
#include <algorithm>
#include <cmath>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::swe {

// rho_i = m_i W(0, h_i) + sum_j m_j W(r_ij, h_j) + sum_k m_k W(r_ik, h_i) (private wall ghosts
// carry h_i), h_i = h0_i (rho0_i / rho_i)^(1/d) >= h_floor h0_i, iterated as a fixed point over all
// particles together (every rho uses the neighbours' h of the previous pass) until
// max_i |rho_i^(k+1) - rho_i^k| / rho_i^k <= nr_tolerance [SWE-SPHysics ac_dw_var_hj_2D.f]. Each
// particle weighs a neighbour with the neighbour's own support, so a daughter of a split
// (h = 0.9 h_parent, a seventh of the mass) and its unsplit neighbours see the same density
// field that the splitting pattern was built for; in the gather form each weighs the other with
// its own h, which left depth errors of -3.2 % .. +2.4 % along the edge of a split zone.
// Ghost rows take their sources' h between passes; h that outgrows the candidate lists
// rebuilds them.
template <int Dim>
DensityStats SweSolver::solve_density_scatter_impl(particles::FluidParticles& f) {
  using K = kernels::CubicSpline<Dim>;
  DensityStats stats;
  std::vector<double>& next = scatter_next_;
  next.resize(n_fluid_);
  for (int pass = 0; pass <= p_.nr_max_iterations; ++pass) {
    double change = 0.0;
    bool outgrown = false;
#pragma omp parallel for if (n_fluid_ > kParallelMin) schedule(static) reduction(max : change)
    for (std::size_t i = 0; i < n_fluid_; ++i) {
      const double hi = f.h[i];
      double S = f.mass[i] * K::value(0.0, hi);
      for (std::size_t o = offsets_[i]; o < offsets_[i + 1]; ++o) {
        const std::size_t j = pairs_[o];
        const double dx = f.x[i] - f.x[j];
        const double r = Dim == 1 ? std::abs(dx) : std::sqrt(dx * dx + (f.y[i] - f.y[j]) * (f.y[i] - f.y[j]));
        if (r < 2.0 * f.h[j]) S += f.mass[j] * K::value(r, f.h[j]);
      }
      for (std::size_t k = vghost_offsets_[i]; k < vghost_offsets_[i + 1]; ++k) {
        const double dx = f.x[i] - vghosts_.x[k], dy = f.y[i] - vghosts_.y[k];
        const double r = std::sqrt(dx * dx + dy * dy);
        if (r < 2.0 * hi) S += vghosts_.mass[k] * K::value(r, hi);
      }
      next[i] = S;
      change = std::max(change, std::abs(S - f.rho[i]) / f.rho[i]);
    }
    for (std::size_t i = 0; i < n_fluid_; ++i) {
      f.rho[i] = next[i];
      const double h = Dim == 1 ? f.h0[i] * f.rho0[i] / next[i] : f.h0[i] * std::sqrt(f.rho0[i] / next[i]);
      f.h[i] = std::max(h, p_.h_floor * f.h0[i]);
      outgrown = outgrown || f.h[i] > search_h_[i];
    }
    stats.iterations = pass + 1;
    refresh_ghosts(f);  // ghost and image rows take the new h and rho of their sources
    if (outgrown) {
      build_neighbours(f);
      stats.rebuilt = true;
      continue;
    }
    if (change <= p_.nr_tolerance) break;
  }
  return stats;
}

template DensityStats SweSolver::solve_density_scatter_impl<1>(particles::FluidParticles&);
template DensityStats SweSolver::solve_density_scatter_impl<2>(particles::FluidParticles&);

}  // namespace sphflood::swe
