// Area density and smoothing length by Newton-Raphson, and the grad-h term Omega [formulation §1.4-1.5].
#include <algorithm>
#include <cmath>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/swe/pair_geometry.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::swe {
namespace {

template <int Dim>
double h_of_rho(double h0, double rho0, double rho) {
  return Dim == 1 ? h0 * rho0 / rho : h0 * std::sqrt(rho0 / rho);
}

// Per particle, with neighbour positions frozen (gather form, so particles are independent):
//   S = sum_j m_j W(r_ij, h),  alpha = -sum_j m_j r_ij W'(r_ij, h),  R = rho - S
//   rho <- rho [1 - d R / (d R + alpha)],  h = h0 (rho0 / rho)^(1/d)
// [Rodriguez-Paz & Bonet 2005; SWE-SPHysics ac_dw_var_2D.f]. If rho would become <= 0 the
// particle switches to the fixed point rho <- S with h >= h0. The iterations stream through
// the row's candidate distances and masses, gathered once (PairGeometry::candidate_distances).
// A particle that converges holds S and alpha at its final h, so Omega and the depth are set
// right there and alpha_impl is not needed (unless virtual walls regenerate their ghosts with
// the final h, see solve_density).
struct NewtonRaphson {
  double rho = 0.0, h = 0.0, alpha = 0.0;
  int iterations = 0;
  bool converged = false, fixed_point = false;
};

// One particle's solve over its `count` candidates at distances rr with masses mm; ws and wd
// hold the terms m_j W and m_j r W' of the current iteration.
template <int Dim>
NewtonRaphson newton_raphson(const SweParameters& p, const particles::FluidParticles& f, std::size_t i,
                             const double* __restrict rr, const double* __restrict mm, double* __restrict ws,
                             double* __restrict wd, std::size_t count) {
  using K = kernels::CubicSpline<Dim>;
  NewtonRaphson s;
  double rho = f.rho[i];
  if (!(rho > 0.0) || !std::isfinite(rho)) {
    // No usable start (a predictor gone wrong): the fixed point from the reference density.
    rho = f.rho0[i];
    s.fixed_point = true;
  }
  double h = h_of_rho<Dim>(f.h0[i], f.rho0[i], rho);
  const double h_floor = p.h_floor * f.h0[i];
  bool floored = h < h_floor;
  if (floored) h = h_floor;
  int it = 0;
  for (; it <= p.nr_max_iterations; ++it) {
    const typename K::AtH kernel(h);
    double S = f.mass[i] * kernel.value(0.0);
    s.alpha = 0.0;
    // No test against the support: beyond 2h the branch-free kernel is exactly 0, and adding
    // +0 leaves the sums as they were. The terms first, in a loop GCC vectorises; then the
    // sums, in order (the same bits as summing the terms where they are formed).
    for (std::size_t c = 0; c < count; ++c) {
      const double r = rr[c];
      ws[c] = mm[c] * kernel.value(r);
      wd[c] = mm[c] * r * kernel.derivative(r);
    }
    for (std::size_t c = 0; c < count; ++c) {
      S += ws[c];
      s.alpha -= wd[c];
    }
    const double R = rho - S;
    if (std::abs(R) <= p.nr_tolerance * rho) {
      s.converged = true;
      break;
    }
    double next = s.fixed_point || floored ? S : rho * (1.0 - Dim * R / (Dim * R + s.alpha));
    if (!s.fixed_point && !(next > 0.0)) {
      s.fixed_point = true;
      next = S;
    }
    rho = next;
    h = h_of_rho<Dim>(f.h0[i], f.rho0[i], rho);
    if (s.fixed_point) h = std::max(h, f.h0[i]);
    if (h < h_floor) {
      // The smoothing-length floor (see SweParameters::h_floor): h is held and rho is the
      // plain summation at that h (a fixed point that converges in one more pass).
      h = h_floor;
      floored = true;
    }
  }
  s.rho = rho;
  s.h = h;
  s.iterations = it;
  return s;
}

// The solve's counts over the rows of one thread, merged in any order.
struct DensityTotals {
  int worst = 0;
  std::size_t fallbacks = 0, unconverged = 0;
  bool outgrown = false;
  void merge(const DensityTotals& o) {
    worst = std::max(worst, o.worst);
    fallbacks += o.fallbacks;
    unconverged += o.unconverged;
    outgrown = outgrown || o.outgrown;
  }
};

}  // namespace

template <int Dim>
DensityStats SweSolver::solve_density_impl(particles::FluidParticles& f) {
  alpha_current_.resize(n_fluid_);
  const PairGeometry<Dim> geometry(pair_inputs(f));
  DensityTotals totals;
  using Scratch = PairScratch<PairGeometry<Dim>::kDistanceColumns>;
  for_each_row<Scratch>(n_fluid_, totals, [&](std::size_t i, Scratch& scratch, DensityTotals& mine) {
    const std::size_t nv = vghost_offsets_[i + 1] - vghost_offsets_[i];
    const std::size_t count = geometry.candidate_distances(i, f.mass.data(), vghosts_.mass.data(), scratch);
    const NewtonRaphson s = newton_raphson<Dim>(p_, f, i, scratch.column(0), scratch.column(1), scratch.column(2),
                                                     scratch.column(3), count);
    f.rho[i] = s.rho;
    f.h[i] = s.h;
    alpha_current_[i] = s.converged && nv == 0 ? 1 : 0;
    if (s.converged) {
      // As alpha_impl: an isolated particle (alpha = 0) gets Omega = 1.
      f.omega[i] = s.alpha > 0.0 ? s.alpha / (Dim * s.rho) : 1.0;
      f.depth[i] = s.rho / kWaterDensity;
    } else {
      ++mine.unconverged;
    }
    mine.worst = std::max(mine.worst, s.iterations);
    if (s.fixed_point) ++mine.fallbacks;
    if (s.h > search_h_[i]) mine.outgrown = true;
  });
  unconverged_ = totals.unconverged;
  DensityStats stats;
  stats.iterations = totals.worst;
  stats.fallbacks = totals.fallbacks;
  stats.rebuilt = totals.outgrown;
  return stats;
}

// alpha_i with the final h_i, Omega_i = alpha_i / (d rho_i) [§1.5]; depth d_i = rho_i / rho_w.
// With `only_stale`, particles whose Newton-Raphson solve already left Omega and the depth at
// the final h are skipped: those that converged with no private wall ghosts then and have none
// now (the same neighbours, h and order of summation, so the same sums bit for bit).
template <int Dim>
void SweSolver::alpha_impl(particles::FluidParticles& f, bool only_stale) {
  using K = kernels::CubicSpline<Dim>;
  const double* x = f.x.data();
  const double* y = f.y.data();
  const double* mass = f.mass.data();
  for_each_row<NoScratch>(n_fluid_, [&](std::size_t i, NoScratch&) {
    if (only_stale && alpha_current_[i] && vghost_offsets_[i + 1] == vghost_offsets_[i]) return;
    const double h = f.h[i], support = 2.0 * h;
    const typename K::AtH kernel(h);
    double alpha = 0.0;
    for (std::size_t o = offsets_[i]; o < offsets_[i + 1]; ++o) {
      const std::size_t j = pairs_[o];
      const double dx = x[i] - x[j];
      const double r = Dim == 1 ? std::abs(dx) : std::sqrt(dx * dx + (y[i] - y[j]) * (y[i] - y[j]));
      if (r < support) alpha -= mass[j] * r * kernel.derivative(r);
    }
    for (std::size_t k = vghost_offsets_[i]; k < vghost_offsets_[i + 1]; ++k) {
      const double dx = x[i] - vghosts_.x[k], dy = y[i] - vghosts_.y[k];
      const double r = std::sqrt(dx * dx + dy * dy);
      if (r < support) alpha -= vghosts_.mass[k] * r * kernel.derivative(r);
    }
    // An isolated particle has alpha = 0 and no defined force; Omega = 1 keeps the arithmetic
    // finite; the fixed-point safeguard then lets its h grow until the h > 100 h0 rule of the
    // time loop removes it.
    f.omega[i] = alpha > 0.0 ? alpha / (Dim * f.rho[i]) : 1.0;
    f.depth[i] = f.rho[i] / kWaterDensity;
  });
}

DensityStats SweSolver::solve_density(particles::FluidParticles& f) {
  if (p_.scatter_density) {
    DensityStats stats;
    {
      const PhaseTimer timer(times_.density);
      generate_virtual_ghosts(f);
      stats = p_.dim == 1 ? solve_density_scatter_impl<1>(f) : solve_density_scatter_impl<2>(f);
    }
    finish_density(f);
    return stats;
  }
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
  if (unconverged_ == 0 && (!virtual_walls_ || virtual_walls_->empty())) {
    // Every particle converged, so Newton-Raphson left Omega and the depth at the final h
    // (the same sums alpha_impl would repeat); without virtual walls the ghosts do not
    // depend on h either. Only the ghost rows remain to be refreshed.
    const PhaseTimer timer(times_.density);
    generate_virtual_ghosts(f);
    refresh_ghosts(f);
    return stats;
  }
  // Otherwise only the particles near a virtual wall (their ghosts scale with h) or that did
  // not converge need alpha again, with the ghosts of the final h.
  const PhaseTimer timer(times_.density);
  generate_virtual_ghosts(f);
  if (p_.dim == 1)
    alpha_impl<1>(f, true);
  else
    alpha_impl<2>(f, true);
  refresh_ghosts(f);
  return stats;
}

void SweSolver::finish_density(particles::FluidParticles& f) {
  const PhaseTimer timer(times_.density);
  generate_virtual_ghosts(f);  // with the final h (the ghost cap scales with h_i / h0_i)
  if (p_.dim == 1)
    alpha_impl<1>(f, false);
  else
    alpha_impl<2>(f, false);
  refresh_ghosts(f);
}

}  // namespace sphflood::swe
