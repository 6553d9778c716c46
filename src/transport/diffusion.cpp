// Pollutant diffusion: explicit isotropic and flux-corrected tensor sub-steps, backward Euler by
// conjugate gradients [formulation §7]; the pair coefficients: diffusion_pairs.cpp.
#include "sphflood/transport/diffusion.hpp"

#include <omp.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "pair_sums.hpp"
#include "sphflood/swe/pair_loop.hpp"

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

// C_i <- C_i + (tau / m_i) sum_j a_ij (C_j - C_i): a convex combination for tau sum_j w_ij <= 1.
// `first`: c is the C that build_pairs saw, whose pair sums it formed.
void Diffusion::explicit_isotropic_step(std::vector<double>& c, std::size_t n,
                                        std::span<const std::size_t> offsets, double tau, bool first) {
  next_.resize(n);
  const double* __restrict cc = c.data();
  const double* __restrict w = weight_.data();
  const std::int32_t* __restrict partner = partner_.data();
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double ci = cc[i];
    double flux = 0.0;
    if (first)
      flux = first_flux_[i];
    else
      for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) flux += w[k] * (cc[partner[k]] - ci);
    next_[i] = ci + tau * flux * inv_mass_[i];
  }
  c.swap(next_);
}

// One flux-corrected sub-step [formulation §7.5; Zalesak 1979] for D = lambda I + R:
//   low order  C^L_i = C_i + (tau / m_i) sum_j (a_ij + b_ij) (C_j - C_i), a_ij the isotropic
//              Cleary-Monaghan weight of lambda, b_ij the clipped Espanol-Revenga weight of R
//              (all >= 0: monotone);
//   high order for the R part: H_ij = m_i m_j (q_i / rho_i + q_j / rho_j) . grad_bar W_ij,
//              q = R M G, G_i = (1 / rho_i) sum_j m_j (C_j - C_i) grad_bar W_ij [Biriukov & Price 2019];
//   A_ij = tau (H_ij - b_ij (C_j - C_i)) (antisymmetric), limited pair by pair so that C_i stays
//   within the extrema of C and C^L over i and its neighbours.
// Only the rank-one part goes through the limiter: the isotropic part keeps the compact
// Cleary-Monaghan stencil, which damps grid-scale noise that the two-first-derivatives form
// cannot see (on the 2-D disc with D = 10 m^2/s: E1 0.006 against 0.025 for the full tensor
// through Biriukov-Price).
template <int Dim>
std::size_t Diffusion::explicit_tensor_step(const particles::FluidParticles& f, std::vector<double>& c,
                                            std::size_t n,
                                            std::span<const std::size_t> offsets, double tau, bool first) {
  next_.resize(n);
  bound_lo_.resize(n);
  bound_hi_.resize(n);
  if (anti_.capacity() < offsets[n]) anti_.reserve(offsets[n] + offsets[n] / 8);
  anti_.resize(offsets[n]);
  limit_.resize(n);
  calm_.resize(n);
  // Every loop reads the partners' values from node_ (one cache line per partner) or, the last,
  // their limits from limit_ (four partners per line), and writes only its own particle's.
  low_order_step<Dim>(f, c, n, offsets, tau, first);
  const std::size_t quiet = limiter_factors(n, offsets, tau);
  limited_update(n, offsets);
  c.swap(next_);
  return quiet;
}

// The low-order update C^L, the local extrema of C and C^L, and q / rho from the corrected
// gradient M_i G_i (see build_pairs). `first`: c is the C that build_pairs saw, which also set
// node_'s C and m and formed this loop's pair sums.
template <int Dim>
void Diffusion::low_order_step(const particles::FluidParticles& f, const std::vector<double>& c, std::size_t n,
                               std::span<const std::size_t> offsets, double tau, bool first) {
  const bool parallel = n > swe::kParallelMin;
  const std::int32_t* __restrict partner = partner_.data();
  const double* __restrict w = weight_.data();
  const double* __restrict gdx = gdx_.data();
  const double* __restrict gdy = gdy_.data();
  Node* node = node_.data();
  std::uint8_t* varies = varies_.data();
  if (!first) {
#pragma omp parallel for if (parallel) schedule(static)
    for (std::size_t i = 0; i < n; ++i) node[i].c = c[i];
  }
#pragma omp parallel for if (parallel) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double ci = node[i].c, mi = node[i].m;
    double flux = 0.0, gx = 0.0, gy = 0.0;
    if (first) {
      flux = first_flux_[i];
      gx = first_gx_[i];
      gy = first_gy_[i];
    } else {
      PairSums ps;
      for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) add_pair<true>(ps, node[partner[k]], ci, w[k], gdx[k], gdy[k]);
      flux = ps.flux;
      gx = ps.gx;
      gy = ps.gy;
      varies[i] = ps.varies;
    }
    const double low = ci + tau * flux / mi;
    node[i].low = low;
    node[i].hi = std::max(ci, low);
    node[i].lo = std::min(ci, low);
    // Corrected gradient M_i G_i (see build_pairs).
    const double gxr = gx / f.rho[i], gyr = gy / f.rho[i];
    gx = corr_xx_[i] * gxr + corr_xy_[i] * gyr;
    gy = corr_xy_[i] * gxr + corr_yy_[i] * gyr;
    // q_i / rho_i, stored directly.
    node[i].qx = (rxx_[i] * gx + rxy_[i] * gy) / f.rho[i];
    node[i].qy = Dim == 2 ? (rxy_[i] * gx + ryy_[i] * gy) / f.rho[i] : 0.0;
  }
}

// Zalesak's R+ and R- of every particle from its antidiffusive fluxes A_ij = tau (H_ij - b_ij
// (C_j - C_i)), and the bounds of its update; returns the quiet particles.
// A quiet particle: C_j = C_i for all its partners j, and likewise for each partner's own
// partners. Then every pair sum of i and of its partners is exactly zero (G = 0, so q = 0),
// every antidiffusive flux of i is tau (0 - b_ij 0) = 0, P+ = P- = 0 and R+ = R- = 1, and the
// update is C^L_i = C_i: the two pair loops below would produce exactly that, so they are
// skipped (the same bits; in a forecast most of the water is clean or uniformly mixed). The
// partners' flags are read only for a particle that is itself uniform.
std::size_t Diffusion::limiter_factors(std::size_t n, std::span<const std::size_t> offsets, double tau) {
  const bool parallel = n > swe::kParallelMin;
  const std::int32_t* __restrict partner = partner_.data();
  const double* __restrict gdx = gdx_.data();
  const double* __restrict gdy = gdy_.data();
  const double* __restrict aniso = aniso_.data();
  double* __restrict anti = anti_.data();
  const Node* node = node_.data();
  Limit* limit = limit_.data();
  const std::uint8_t* varies = varies_.data();
  std::size_t quiet = 0;
#pragma omp parallel for if (parallel) schedule(static) reduction(+ : quiet)
  for (std::size_t i = 0; i < n; ++i) {
    const double ci = node[i].c, m = node[i].m, qxi = node[i].qx, qyi = node[i].qy, low_i = node[i].low;
    double pp = 0.0, pm = 0.0;
    double c_max = node[i].hi, c_min = node[i].lo;
    bool calm = varies[i] == 0;
    for (std::size_t k = offsets[i]; calm && k < row_end_[i]; ++k) calm = varies[partner[k]] == 0;
    calm_[i] = calm;
    if (calm) {
      // Its own extrema bound the last loop's clamp: C^L_i lies within them, as it lies within
      // the neighbourhood's, so the clamp returns it alike.
      ++quiet;
      limit[i] = Limit{1.0, 1.0};
      bound_lo_[i] = c_min;
      bound_hi_[i] = c_max;
      continue;
    }
    for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) {
      const Node& np = node[partner[k]];
      const double high = (m * np.m) * ((qxi + np.qx) * gdx[k] + (qyi + np.qy) * gdy[k]);
      const double a = tau * (high - aniso[k] * (np.c - ci));
      anti[k] = a;
      // max(a, 0) as (a + |a|) / 2 and min(a, 0) as the rest, both exact and branch-free (GCC
      // made a branch of one of them, on a sign that follows no pattern).
      const double a_plus = 0.5 * (a + std::abs(a));
      pp += a_plus;
      pm += a - a_plus;
      c_max = std::max(c_max, np.hi);
      c_min = std::min(c_min, np.lo);
    }
    limit[i].plus = pp > 0.0 ? std::min(1.0, m * (c_max - low_i) / pp) : 1.0;
    limit[i].minus = pm < 0.0 ? std::min(1.0, m * (c_min - low_i) / pm) : 1.0;
    bound_lo_[i] = c_min;
    bound_hi_[i] = c_max;
  }
  return quiet;
}

// C_i = C^L_i + (1 / m_i) sum_j min(R_i, R_j) A_ij, each limit applied to its sign of A_ij.
void Diffusion::limited_update(std::size_t n, std::span<const std::size_t> offsets) {
  const bool parallel = n > swe::kParallelMin;
  const std::int32_t* __restrict partner = partner_.data();
  const double* __restrict anti = anti_.data();
  const Node* node = node_.data();
  const Limit* limit = limit_.data();
#pragma omp parallel for if (parallel) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double rp = limit[i].plus, rm = limit[i].minus;
    double corr = 0.0;
    const bool calm = calm_[i] != 0;
    for (std::size_t k = offsets[i]; !calm && k < row_end_[i]; ++k) {
      const Limit& np = limit[partner[k]];
      const double a = anti[k];
      // Both limits, each applied to its part of a (one of them is 0): the sign of a follows
      // no pattern, and GCC made a branch of a select.
      const double a_plus = 0.5 * (a + std::abs(a));
      corr += std::min(rp, np.minus) * a_plus + std::min(rm, np.plus) * (a - a_plus);
    }
    // The limiter keeps C_i within its bounds up to the rounding of the products above (~1e-16
    // of |C^L_i|, which could still leave -1e-105 where C ~ 0); the clamp removes that.
    next_[i] = std::clamp(node[i].low + corr / node[i].m, bound_lo_[i], bound_hi_[i]);
  }
}

// Backward Euler (M + tau L) C^{n+1} = M C^n with M = diag(m_i), L the pair Laplacian of a_ij:
// a symmetric M-matrix, so the exact solution is bounded by the old extrema for any tau. The
// result is then recomputed in flux form, C_i = C_i^n + (tau / m_i) sum_j a_ij (X_j - X_i) from
// the CG solution X, which makes the mass exchange antisymmetric whatever the solver residual;
// the remaining O(residual) excursions beyond the old extrema are clamped and their mass counted.
void Diffusion::implicit_step(const particles::FluidParticles& f, std::vector<double>& c,
                              std::size_t n, std::span<const std::size_t> offsets, double tau,
                              DiffusionStats& stats) {
  // Assembled row by row in compressed row-major form (columns sorted, duplicates merged: a
  // row may see two images of one particle in a short periodic domain); the storage is reused.
  auto& a = matrix_;
  a.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  a.reserve(static_cast<Eigen::Index>(offsets[n] + n));
  Eigen::VectorXd b(static_cast<Eigen::Index>(n)), x0(static_cast<Eigen::Index>(n));
  std::vector<std::pair<std::int32_t, double>> row;
  for (std::size_t i = 0; i < n; ++i) {
    row.clear();
    double diag = f.mass[i];
    for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) {
      if (weight_[k] == 0.0) continue;
      diag += tau * weight_[k];
      row.emplace_back(partner_[k], -tau * weight_[k]);
    }
    row.emplace_back(static_cast<std::int32_t>(i), diag);
    std::sort(row.begin(), row.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    a.startVec(static_cast<Eigen::Index>(i));
    for (std::size_t k = 0; k < row.size(); ++k) {
      double v = row[k].second;
      while (k + 1 < row.size() && row[k + 1].first == row[k].first) v += row[++k].second;
      a.insertBack(static_cast<Eigen::Index>(i), row[k].first) = v;
    }
    b[static_cast<Eigen::Index>(i)] = f.mass[i] * c[i];
    x0[static_cast<Eigen::Index>(i)] = c[i];
  }
  a.finalize();
  Eigen::ConjugateGradient<RowMatrix, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> cg;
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
    for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) flux += weight_[k] * (x[partner_[k]] - xi);
    const double v = c[i] + tau * flux / f.mass[i];
    const double bounded = std::clamp(v, lo, hi);
    clamp += f.mass[i] / kWaterDensity * (bounded - v);
    next_[i] = bounded;
  }
  stats.clamp_mass += clamp;
  c.swap(next_);
}

void Diffusion::store_weights(std::size_t n, std::span<const std::size_t> offsets, bool tensor) {
  if (tensor)
    store_weights<true>(n, offsets);
  else
    store_weights<false>(n, offsets);
}

// The first species' explicit sub-steps of length tau; the first uses build_pairs' sums.
void Diffusion::explicit_substeps(const particles::FluidParticles& f, std::vector<double>& c, std::size_t n,
                                  std::span<const std::size_t> offsets, double tau, bool tensor,
                                  DiffusionStats& stats) {
  for (int k = 0; k < stats.substeps; ++k) {
    if (tensor) {
      stats.quiet_rows += static_cast<long>(explicit_tensor_step<2>(f, c, n, offsets, tau, k == 0));
      stats.limiter_rows += static_cast<long>(n);
    } else
      explicit_isotropic_step(c, n, offsets, tau, k == 0);
  }
}

DiffusionStats Diffusion::advance(particles::FluidParticles& f, std::size_t n,
                                  const DiffusivityField& d, std::span<const std::size_t> offsets,
                                  std::span<const std::int32_t> row_source, double dt,
                                  const CandidatePairs& pairs) {
  DiffusionStats stats;
  if (dt <= 0.0 || n == 0 || d.max_trace <= 0.0) return stats;
  if (s_.op == DiffusionOperator::kIsotropic && !d.isotropic)
    throw InputError("transport.operator = \"isotropic\" needs an isotropic D (D_L = D_T); "
                     "use \"tensor\" or \"auto\" for a flow-aligned tensor");
  const bool tensor = s_.dim == 2 && (s_.op == DiffusionOperator::kTensor ||
                                      (s_.op == DiffusionOperator::kAuto && !d.isotropic));
  if (s_.dim == 1)
    build_pairs<1, false>(f, n, d, offsets, row_source, pairs);
  else if (tensor)
    build_pairs<2, true>(f, n, d, offsets, row_source, pairs);
  else
    build_pairs<2, false>(f, n, d, offsets, row_source, pairs);
  const double max_sum = *std::max_element(row_sum_.begin(), row_sum_.end());
  if (!(max_sum > 0.0)) return stats;
  stats.tensor = tensor;
  stats.stable_dt = 1.0 / max_sum;
  const double steps = std::ceil(dt / (s_.safety * stats.stable_dt));
  stats.implicit = s_.stepping == DiffusionStepping::kImplicit ||
                   (s_.stepping == DiffusionStepping::kAuto && steps > s_.implicit_above);
  auto& c = conc_;
  c.assign(f.conc.begin(), f.conc.begin() + static_cast<std::ptrdiff_t>(n));
  // Explicit steps need at most a few million sub-steps; beyond that the run is hopeless.
  if (!stats.implicit && steps > 1e7)
    throw NumericalError("explicit pollutant diffusion would need " + std::to_string(steps) +
                         " sub-steps in one flow step; set transport.stepping = \"auto\" or \"implicit\"");
  // The first sub-step needs only the sums of build_pairs; the weights themselves only the
  // next ones and the implicit step.
  if (stats.implicit || steps > 1.0) store_weights(n, offsets, tensor);
  if (stats.implicit) {
    stats.substeps = 1;
    implicit_step(f, c, n, offsets, dt, stats);
  } else {
    stats.substeps = static_cast<int>(steps);
    explicit_substeps(f, c, n, offsets, dt / stats.substeps, tensor, stats);
  }
  std::copy(c.begin(), c.end(), f.conc.begin());
  if (!f.species_conc.empty()) {
    // The other species see the same pairs and weights (one set per flow step), each in its own
    // pass; the first sub-step's pair sums were formed with species 0, so their sub-steps all sum.
    if (!(stats.implicit || steps > 1.0)) store_weights(n, offsets, tensor);
    stats.species_clamp_mass.assign(f.species_conc.size(), 0.0);
    for (std::size_t s = 0; s < f.species_conc.size(); ++s)
      stats.species_clamp_mass[s] = diffuse_species(f, f.species_conc[s], n, offsets, dt, tensor, stats);
  }
  return stats;
}

double Diffusion::diffuse_species(const particles::FluidParticles& f, std::vector<double>& conc, std::size_t n,
                                  std::span<const std::size_t> offsets, double dt, bool tensor,
                                  const DiffusionStats& plan) {
  // A species absent from the water stays absent: nothing to exchange.
  if (std::all_of(conc.begin(), conc.begin() + static_cast<std::ptrdiff_t>(n), [](double v) { return v == 0.0; }))
    return 0.0;
  auto& c = conc_;
  c.assign(conc.begin(), conc.begin() + static_cast<std::ptrdiff_t>(n));
  DiffusionStats own;
  if (plan.implicit) {
    implicit_step(f, c, n, offsets, dt, own);
  } else {
    const double tau = dt / plan.substeps;
    for (int k = 0; k < plan.substeps; ++k) {
      if (tensor)
        explicit_tensor_step<2>(f, c, n, offsets, tau, false);
      else
        explicit_isotropic_step(c, n, offsets, tau, false);
    }
  }
  std::copy(c.begin(), c.end(), conc.begin());
  return own.clamp_mass;
}

}  // namespace sphflood::transport
