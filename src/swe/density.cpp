// Area density and smoothing length by Newton-Raphson, and the grad-h term Omega [formulation §1.4-1.5].
#include <algorithm>
#include <cmath>

#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::swe {
namespace {

template <int Dim>
double h_of_rho(double h0, double rho0, double rho) {
  return Dim == 1 ? h0 * rho0 / rho : h0 * std::sqrt(rho0 / rho);
}

}  // namespace

// Per particle, with neighbour positions frozen (gather form, so particles are independent):
//   S = sum_j m_j W(r_ij, h),  alpha = -sum_j m_j r_ij W'(r_ij, h),  R = rho - S
//   rho <- rho [1 - d R / (d R + alpha)],  h = h0 (rho0 / rho)^(1/d)
// [Rodriguez-Paz & Bonet 2005; SWE-SPHysics ac_dw_var_2D.f]. If rho would become <= 0 the
// particle switches to the fixed point rho <- S with h >= h0.
template <int Dim>
DensityStats SweSolver::solve_density_impl(particles::FluidParticles& f) {
  using K = kernels::CubicSpline<Dim>;
  DensityStats stats;
  int worst = 0;
  std::size_t fallbacks = 0;
  bool outgrown = false;
#pragma omp parallel for if (n_fluid_ > kParallelMin) schedule(dynamic, 256) reduction(max : worst) reduction(+ : fallbacks) \
    reduction(|| : outgrown)
  for (std::size_t i = 0; i < n_fluid_; ++i) {
    double rho = f.rho[i];
    bool fixed_point = false;
    if (!(rho > 0.0) || !std::isfinite(rho)) {
      // No usable start (a predictor gone wrong): the fixed point from the reference density.
      rho = f.rho0[i];
      fixed_point = true;
    }
    double h = h_of_rho<Dim>(f.h0[i], f.rho0[i], rho);
    const double h_floor = p_.h_floor * f.h0[i];
    bool floored = h < h_floor;
    if (floored) h = h_floor;
    int it = 0;
    for (; it <= p_.nr_max_iterations; ++it) {
      double S = f.mass[i] * K::value(0.0, h), alpha = 0.0;
      const double support = 2.0 * h;
      for (std::size_t o = offsets_[i]; o < offsets_[i + 1]; ++o) {
        const std::size_t j = pairs_[o];
        const double dx = f.x[i] - f.x[j];
        const double r = Dim == 1 ? std::abs(dx) : std::sqrt(dx * dx + (f.y[i] - f.y[j]) * (f.y[i] - f.y[j]));
        if (r >= support) continue;
        S += f.mass[j] * K::value(r, h);
        alpha -= f.mass[j] * r * K::derivative(r, h);
      }
      for (std::size_t k = vghost_offsets_[i]; k < vghost_offsets_[i + 1]; ++k) {
        const double dx = f.x[i] - vghosts_.x[k], dy = f.y[i] - vghosts_.y[k];
        const double r = std::sqrt(dx * dx + dy * dy);
        if (r >= support) continue;
        S += vghosts_.mass[k] * K::value(r, h);
        alpha -= vghosts_.mass[k] * r * K::derivative(r, h);
      }
      const double R = rho - S;
      if (std::abs(R) <= p_.nr_tolerance * rho) break;
      double next = fixed_point || floored ? S : rho * (1.0 - Dim * R / (Dim * R + alpha));
      if (!fixed_point && !(next > 0.0)) {
        fixed_point = true;
        next = S;
      }
      rho = next;
      h = h_of_rho<Dim>(f.h0[i], f.rho0[i], rho);
      if (fixed_point) h = std::max(h, f.h0[i]);
      if (h < h_floor) {
        // The smoothing-length floor (see SweParameters::h_floor): h is held and rho is the
        // plain summation at that h (a fixed point that converges in one more pass).
        h = h_floor;
        floored = true;
      }
    }
    f.rho[i] = rho;
    f.h[i] = h;
    worst = std::max(worst, it);
    if (fixed_point) ++fallbacks;
    if (h > search_h_[i]) outgrown = true;
  }
  stats.iterations = worst;
  stats.fallbacks = fallbacks;
  stats.rebuilt = outgrown;
  return stats;
}

// alpha_i with the final h_i, Omega_i = alpha_i / (d rho_i) [§1.5]; depth d_i = rho_i / rho_w.
template <int Dim>
void SweSolver::alpha_impl(particles::FluidParticles& f) {
  using K = kernels::CubicSpline<Dim>;
#pragma omp parallel for if (n_fluid_ > kParallelMin) schedule(dynamic, 256)
  for (std::size_t i = 0; i < n_fluid_; ++i) {
    const double h = f.h[i], support = 2.0 * h;
    double alpha = 0.0;
    for (std::size_t o = offsets_[i]; o < offsets_[i + 1]; ++o) {
      const std::size_t j = pairs_[o];
      const double dx = f.x[i] - f.x[j];
      const double r = Dim == 1 ? std::abs(dx) : std::sqrt(dx * dx + (f.y[i] - f.y[j]) * (f.y[i] - f.y[j]));
      if (r < support) alpha -= f.mass[j] * r * K::derivative(r, h);
    }
    for (std::size_t k = vghost_offsets_[i]; k < vghost_offsets_[i + 1]; ++k) {
      const double dx = f.x[i] - vghosts_.x[k], dy = f.y[i] - vghosts_.y[k];
      const double r = std::sqrt(dx * dx + dy * dy);
      if (r < support) alpha -= vghosts_.mass[k] * r * K::derivative(r, h);
    }
    // An isolated particle has alpha = 0 and no defined force; Omega = 1 keeps the arithmetic
    // finite; the fixed-point safeguard then lets its h grow until the h > 100 h0 rule of the
    // time loop removes it.
    f.omega[i] = alpha > 0.0 ? alpha / (Dim * f.rho[i]) : 1.0;
    f.depth[i] = f.rho[i] / kWaterDensity;
  }
}

DensityStats SweSolver::solve_density(particles::FluidParticles& f) {
  double rebuild = 0.0;  // a neighbour rebuild inside the solve counts as neighbour search
  DensityStats stats;
  {
    const PhaseTimer timer(times_.density);
    generate_virtual_ghosts(f);
    stats = p_.dim == 1 ? solve_density_impl<1>(f) : solve_density_impl<2>(f);
    if (stats.rebuilt) {
      // Some h grew past the candidate radius: rebuild with the new h and solve again.
      refresh_ghosts(f);
      {
        const PhaseTimer rebuild_timer(rebuild);
        build_neighbours(f);
      }
      const DensityStats again = p_.dim == 1 ? solve_density_impl<1>(f) : solve_density_impl<2>(f);
      stats.iterations = std::max(stats.iterations, again.iterations);
      stats.fallbacks += again.fallbacks;
    }
  }
  times_.density -= rebuild;
  times_.neighbours += rebuild;
  finish_density(f);
  return stats;
}

void SweSolver::finish_density(particles::FluidParticles& f) {
  const PhaseTimer timer(times_.density);
  generate_virtual_ghosts(f);  // with the final h (the ghost cap scales with h_i / h0_i)
  if (p_.dim == 1)
    alpha_impl<1>(f);
  else
    alpha_impl<2>(f);
  refresh_ghosts(f);
}

}  // namespace sphflood::swe
