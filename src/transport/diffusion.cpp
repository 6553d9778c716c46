// Pollutant diffusion: pair coefficients, explicit isotropic and flux-corrected tensor sub-steps,
// backward Euler by conjugate gradients [formulation §7].
#include "sphflood/transport/diffusion.hpp"

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::transport {

PairMean pair_mean_from_name(const std::string& name) {
  if (name == "arithmetic") return PairMean::kArithmetic;
  if (name == "harmonic") return PairMean::kHarmonic;
  throw InputError("transport.pair_mean must be \"arithmetic\" or \"harmonic\" (got \"" + name + "\")");
}

DiffusionOperator diffusion_operator_from_name(const std::string& name) {
  if (name == "isotropic") return DiffusionOperator::kIsotropic;
  if (name == "tensor") return DiffusionOperator::kTensor;
  if (name == "auto") return DiffusionOperator::kAuto;
  throw InputError("transport.operator must be \"auto\", \"isotropic\" or \"tensor\" (got \"" + name + "\")");
}

std::string to_string(DiffusionOperator op) {
  switch (op) {
    case DiffusionOperator::kIsotropic: return "isotropic";
    case DiffusionOperator::kTensor: return "tensor";
    case DiffusionOperator::kAuto: return "auto";
  }
  return "?";
}

DiffusionStepping diffusion_stepping_from_name(const std::string& name) {
  if (name == "explicit") return DiffusionStepping::kExplicit;
  if (name == "implicit") return DiffusionStepping::kImplicit;
  if (name == "auto") return DiffusionStepping::kAuto;
  throw InputError("transport.stepping must be \"auto\", \"explicit\" or \"implicit\" (got \"" + name + "\")");
}

Diffusion::Diffusion(DiffusionSettings settings) : s_(settings) {
  if (!(s_.safety > 0.0 && s_.safety <= 1.0)) throw InputError("diffusion safety factor must be in (0, 1]");
  if (s_.implicit_above < 1) throw InputError("transport.implicit_above must be >= 1 sub-step");
  if (s_.dim != 1 && s_.dim != 2) throw InputError("diffusion: dimension must be 1 or 2");
}

// Pair coefficients, computed so that the entry of (i, j) in row i and that of (j, i) in row j
// are bitwise equal (every product and sum is written symmetrically in i and j): the pairwise
// exchanges then cancel exactly and the pollutant mass is conserved to the last bits.
//   a_ij = (m_i m_j / (rho_i rho_j)) K_ij F_ij,  F_ij = -(x_ij . grad_bar W_ij) / (r^2 + eta^2),
// with K_ij the pair mean of rho D (isotropic), or for a tensor the Espanol-Revenga weight
// (d + 2) e.K.e - tr K with K = (rho_i D_i + rho_j D_j) / 2, clipped at zero (§7.3).
template <int Dim>
void Diffusion::build_pairs(const particles::FluidParticles& f, std::size_t n,
                            const DiffusivityField& d, bool tensor,
                            std::span<const std::size_t> offsets,
                            std::span<const std::uint32_t> pairs,
                            std::span<const std::int32_t> row_source) {
  using K = kernels::CubicSpline<Dim>;
  const std::size_t entries = offsets[n];
  partner_.assign(entries, -1);
  weight_.assign(entries, 0.0);
  if (tensor) {
    grad_.assign(entries, 0.0);
    dx_.assign(entries, 0.0);
    dy_.assign(entries, 0.0);
  }
  row_sum_.assign(n, 0.0);
  // Lattice normalisation of the isotropic operator: on any particle arrangement the pair sum
  // N_i = (1/d) sum_j V_j r_ij^2 F_ij approximates 1 (it is 1 for the continuous kernel with
  // eta = 0), but with h = 1.2 dx it is 1.008 in 1-D: a resolution-independent bias of D that
  // keeps the error from converging. Scaling each pair by the mean of 1 / N_i and 1 / N_j removes
  // it while keeping the pair weights symmetric and non-negative. Wall ghosts count in N_i (the
  // support is full there); at a wet/dry edge the factor is capped.
  norm_.assign(n, 1.0);
  if (!tensor && s_.lattice_correction) {
#pragma omp parallel for if (n > swe::kParallelMin) schedule(dynamic, 256)
    for (std::size_t i = 0; i < n; ++i) {
      double sum = 0.0;
      for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
        const std::size_t j = pairs[o];
        const double dx = f.x[i] - f.x[j], dy = Dim == 2 ? f.y[i] - f.y[j] : 0.0;
        const double r2 = dx * dx + dy * dy;
        const double r = std::sqrt(r2);
        const double hi = f.h[i], hj = f.h[j];
        if (r <= 0.0 || (r >= 2.0 * hi && r >= 2.0 * hj)) continue;
        const double dw = 0.5 * (K::derivative(r, hi) + K::derivative(r, hj));
        const double h_bar = 0.5 * (hi + hj);
        sum += f.mass[j] / f.rho[j] * r2 * (-r * dw / (r2 + 0.01 * h_bar * h_bar));
      }
      norm_[i] = std::clamp(Dim / sum, 2.0 / 3.0, 1.5);
    }
  }
#pragma omp parallel for if (n > swe::kParallelMin) schedule(dynamic, 256)
  for (std::size_t i = 0; i < n; ++i) {
    const double rdi = f.rho[i] * d.xx[i];
    double sum = 0.0;
    for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
      const std::size_t j = pairs[o];
      const std::int32_t p = j < row_source.size() ? row_source[j] : -1;
      if (p < 0 || static_cast<std::size_t>(p) == i) continue;  // wall ghost, or own image: no flux
      const double dx = f.x[i] - f.x[j], dy = Dim == 2 ? f.y[i] - f.y[j] : 0.0;
      const double r2 = dx * dx + dy * dy;
      const double r = std::sqrt(r2);
      const double hi = f.h[i], hj = f.h[p];
      if (r <= 0.0 || (r >= 2.0 * hi && r >= 2.0 * hj)) continue;
      const double dw = 0.5 * (K::derivative(r, hi) + K::derivative(r, hj));  // <= 0
      const double h_bar = 0.5 * (hi + hj);
      const double F = -r * dw / (r2 + 0.01 * h_bar * h_bar);
      double kij = 0.0;
      if (!tensor) {
        const double rdj = f.rho[p] * d.xx[p];
        kij = s_.mean == PairMean::kArithmetic ? rdi + rdj
                                               : (rdi + rdj > 0.0 ? 4.0 * (rdi * rdj) / (rdi + rdj) : 0.0);
      } else {
        const double kxx = 0.5 * (f.rho[i] * d.xx[i] + f.rho[p] * d.xx[p]);
        const double kxy = 0.5 * (f.rho[i] * d.xy[i] + f.rho[p] * d.xy[p]);
        const double kyy = 0.5 * (f.rho[i] * d.yy[i] + f.rho[p] * d.yy[p]);
        const double ee = (dx * dx * kxx + 2.0 * (dx * dy) * kxy + dy * dy * kyy) / r2;
        kij = std::max(0.0, (Dim + 2) * ee - (kxx + kyy));
        grad_[o] = dw / r;
        dx_[o] = dx;
        dy_[o] = dy;
      }
      partner_[o] = p;
      const double a = (f.mass[i] * f.mass[p]) / (f.rho[i] * f.rho[p]) * kij * F * (0.5 * (norm_[i] + norm_[p]));
      weight_[o] = a;
      sum += a;
    }
    row_sum_[i] = sum / f.mass[i];
  }
}

// C_i <- C_i + (tau / m_i) sum_j a_ij (C_j - C_i): a convex combination for tau sum_j w_ij <= 1.
void Diffusion::explicit_isotropic_step(std::vector<double>& c, std::size_t n,
                                        std::span<const std::size_t> offsets, double tau) {
  next_.resize(n);
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double flux = 0.0;
    for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
      const std::int32_t p = partner_[o];
      if (p >= 0) flux += weight_[o] * (c[p] - c[i]);
    }
    next_[i] = c[i] + tau * flux * inv_mass_[i];
  }
  c.swap(next_);
}

// One flux-corrected sub-step [formulation §7.5; Zalesak 1979]:
//   low order  C^L_i = C_i + (tau / m_i) sum_j a_ij (C_j - C_i)        (clipped weights, monotone)
//   high order H_ij  = m_i m_j (q_i / rho_i + q_j / rho_j) . grad_bar W_ij,  q = D G,
//              G_i   = (1 / rho_i) sum_j m_j (C_j - C_i) grad_bar W_ij       [Biriukov & Price 2019]
//   A_ij = tau (H_ij - a_ij (C_j - C_i)) (antisymmetric), limited pair by pair so that C_i stays
//   within the extrema of C and C^L over i and its neighbours.
template <int Dim>
void Diffusion::explicit_tensor_step(const particles::FluidParticles& f, std::vector<double>& c,
                                     std::size_t n, const DiffusivityField& d,
                                     std::span<const std::size_t> offsets, double tau) {
  low_.resize(n);
  gx_.resize(n);
  gy_.resize(n);
  qx_.resize(n);
  qy_.resize(n);
  next_.resize(n);
  p_plus_.resize(n);
  p_minus_.resize(n);
  r_plus_.resize(n);
  r_minus_.resize(n);
  anti_.resize(offsets[n]);
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double flux = 0.0, gx = 0.0, gy = 0.0;
    for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
      const std::int32_t p = partner_[o];
      if (p < 0) continue;
      const double dc = c[p] - c[i];
      flux += weight_[o] * dc;
      const double s = f.mass[p] * dc * grad_[o];
      gx += s * dx_[o];
      gy += s * dy_[o];
    }
    low_[i] = c[i] + tau * flux / f.mass[i];
    gx /= f.rho[i];
    gy /= f.rho[i];
    // q_i / rho_i, stored directly.
    qx_[i] = (d.xx[i] * gx + d.xy[i] * gy) / f.rho[i];
    qy_[i] = Dim == 2 ? (d.xy[i] * gx + d.yy[i] * gy) / f.rho[i] : 0.0;
  }
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double pp = 0.0, pm = 0.0;
    double c_max = std::max(c[i], low_[i]), c_min = std::min(c[i], low_[i]);
    for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
      const std::int32_t p = partner_[o];
      if (p < 0) {
        anti_[o] = 0.0;
        continue;
      }
      const double g = grad_[o];
      const double high = (f.mass[i] * f.mass[p]) *
                          ((qx_[i] + qx_[p]) * (g * dx_[o]) + (qy_[i] + qy_[p]) * (g * dy_[o]));
      const double a = tau * (high - weight_[o] * (c[p] - c[i]));
      anti_[o] = a;
      if (a > 0.0) pp += a; else pm += a;
      c_max = std::max({c_max, c[p], low_[p]});
      c_min = std::min({c_min, c[p], low_[p]});
    }
    const double m = f.mass[i];
    p_plus_[i] = pp;
    p_minus_[i] = pm;
    r_plus_[i] = pp > 0.0 ? std::min(1.0, m * (c_max - low_[i]) / pp) : 1.0;
    r_minus_[i] = pm < 0.0 ? std::min(1.0, m * (c_min - low_[i]) / pm) : 1.0;
  }
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    double corr = 0.0;
    for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
      const std::int32_t p = partner_[o];
      const double a = anti_[o];
      if (p < 0 || a == 0.0) continue;
      const double lim = a > 0.0 ? std::min(r_plus_[i], r_minus_[p]) : std::min(r_minus_[i], r_plus_[p]);
      corr += lim * a;
    }
    next_[i] = low_[i] + corr / f.mass[i];
  }
  c.swap(next_);
}

// Backward Euler (M + tau L) C^{n+1} = M C^n with M = diag(m_i), L the pair Laplacian of a_ij:
// a symmetric M-matrix, so the exact solution is bounded by the old extrema for any tau. The
// result is then recomputed in flux form, C_i = C_i^n + (tau / m_i) sum_j a_ij (X_j - X_i) from
// the CG solution X, which makes the mass exchange antisymmetric whatever the solver residual;
// the remaining O(residual) excursions beyond the old extrema are clamped and their mass counted.
void Diffusion::implicit_step(const particles::FluidParticles& f, std::vector<double>& c,
                              std::size_t n, std::span<const std::size_t> offsets, double tau,
                              DiffusionStats& stats) {
  using SparseMatrix = Eigen::SparseMatrix<double>;
  std::vector<Eigen::Triplet<double>> triplets;
  triplets.reserve(offsets[n] + n);
  Eigen::VectorXd b(static_cast<Eigen::Index>(n)), x0(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    double diag = f.mass[i];
    for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
      const std::int32_t p = partner_[o];
      if (p < 0 || weight_[o] == 0.0) continue;
      diag += tau * weight_[o];
      triplets.emplace_back(static_cast<int>(i), p, -tau * weight_[o]);
    }
    triplets.emplace_back(static_cast<int>(i), static_cast<int>(i), diag);
    b[static_cast<Eigen::Index>(i)] = f.mass[i] * c[i];
    x0[static_cast<Eigen::Index>(i)] = c[i];
  }
  SparseMatrix a(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  a.setFromTriplets(triplets.begin(), triplets.end());
  Eigen::ConjugateGradient<SparseMatrix, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> cg;
  cg.setTolerance(s_.cg_tolerance);
  cg.setMaxIterations(s_.cg_max_iterations);
  cg.compute(a);
  const Eigen::VectorXd x = cg.solveWithGuess(b, x0);
  stats.cg_iterations = static_cast<int>(cg.iterations());
  stats.cg_residual = cg.error();
  if (cg.info() != Eigen::Success && !(cg.error() < 1e3 * s_.cg_tolerance))
    throw NumericalError("implicit pollutant diffusion: conjugate gradients did not converge (relative residual " +
                         std::to_string(cg.error()) + " after " + std::to_string(cg.iterations()) +
                         " iterations); set transport.stepping = \"explicit\"");
  const auto [lo_it, hi_it] = std::minmax_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n));
  const double lo = *lo_it, hi = *hi_it;
  next_.resize(n);
  double clamp = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[static_cast<Eigen::Index>(i)];
    double flux = 0.0;
    for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
      const std::int32_t p = partner_[o];
      if (p >= 0) flux += weight_[o] * (x[p] - xi);
    }
    const double v = c[i] + tau * flux / f.mass[i];
    const double bounded = std::clamp(v, lo, hi);
    clamp += f.mass[i] / kWaterDensity * (bounded - v);
    next_[i] = bounded;
  }
  stats.clamp_mass += clamp;
  c.swap(next_);
}

DiffusionStats Diffusion::advance(particles::FluidParticles& f, std::size_t n,
                                  const DiffusivityField& d, std::span<const std::size_t> offsets,
                                  std::span<const std::uint32_t> pairs,
                                  std::span<const std::int32_t> row_source, double dt) {
  DiffusionStats stats;
  if (dt <= 0.0 || n == 0 || d.max_trace <= 0.0) return stats;
  if (s_.op == DiffusionOperator::kIsotropic && !d.isotropic)
    throw InputError("transport.operator = \"isotropic\" needs an isotropic D (D_L = D_T); "
                     "use \"tensor\" or \"auto\" for a flow-aligned tensor");
  const bool tensor = s_.dim == 2 && (s_.op == DiffusionOperator::kTensor ||
                                      (s_.op == DiffusionOperator::kAuto && !d.isotropic));
  if (s_.dim == 1)
    build_pairs<1>(f, n, d, false, offsets, pairs, row_source);
  else
    build_pairs<2>(f, n, d, tensor, offsets, pairs, row_source);
  const double max_sum = *std::max_element(row_sum_.begin(), row_sum_.end());
  if (!(max_sum > 0.0)) return stats;
  stats.tensor = tensor;
  stats.stable_dt = 1.0 / max_sum;
  const double steps = std::ceil(dt / (s_.safety * stats.stable_dt));
  stats.implicit = s_.stepping == DiffusionStepping::kImplicit ||
                   (s_.stepping == DiffusionStepping::kAuto && steps > s_.implicit_above);
  std::vector<double> c(f.conc.begin(), f.conc.begin() + static_cast<std::ptrdiff_t>(n));
  if (stats.implicit) {
    stats.substeps = 1;
    implicit_step(f, c, n, offsets, dt, stats);
  } else {
    // Explicit steps need at most a few million sub-steps; beyond that the run is hopeless.
    if (steps > 1e7)
      throw NumericalError("explicit pollutant diffusion would need " + std::to_string(steps) +
                           " sub-steps in one flow step; set transport.stepping = \"auto\" or \"implicit\"");
    stats.substeps = static_cast<int>(steps);
    const double tau = dt / stats.substeps;
    if (!tensor) {
      inv_mass_.resize(n);
      for (std::size_t i = 0; i < n; ++i) inv_mass_[i] = 1.0 / f.mass[i];
    }
    for (int k = 0; k < stats.substeps; ++k) {
      if (tensor)
        explicit_tensor_step<2>(f, c, n, d, offsets, tau);
      else
        explicit_isotropic_step(c, n, offsets, tau);
    }
  }
  std::copy(c.begin(), c.end(), f.conc.begin());
  return stats;
}

}  // namespace sphflood::transport
