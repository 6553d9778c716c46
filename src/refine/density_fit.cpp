// The density fit after splitting and merging: smoothing lengths that restore the scatter density.
#include "sphflood/refine/density_fit.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::refine {
namespace {

using K = kernels::CubicSpline<2>;

// The fluid row whose h a row carries (itself, a ghost's source), or n_fluid for a row with a
// fixed h (an open-boundary buffer).
std::size_t source_row(const PairView& view, std::size_t j) {
  if (j < view.n_fluid) return j;
  const std::size_t k = j - view.n_fluid;
  return k < view.ghost_source.size() ? view.ghost_source[k] : view.n_fluid;
}

// h of row j: its own, or its source's for a ghost (ghost rows copy it only when refreshed).
double row_h(const particles::FluidParticles& f, const PairView& view, std::size_t j) {
  const std::size_t s = source_row(view, j);
  return s < view.n_fluid ? f.h[s] : f.h[j];
}

double distance(const particles::FluidParticles& f, std::size_t i, std::size_t j) {
  return std::hypot(f.x[i] - f.x[j], f.y[i] - f.y[j]);
}

// h dW(r, h)/dh: with W = norm(h) f(q), q = r / h, in 2-D it is -norm(h) (2 f(q) + q f'(q)).
double log_h_derivative(double r, double h) {
  const double q = r / h;
  if (q >= K::kSupport) return 0.0;
  return -K::norm(h) * (2.0 * K::shape(q) + q * K::shape_derivative(q));
}

// The row's Jacobian entries d rho_i / d log h_j over the free j (a source and its images
// separately; the sparse assembly adds them up).
void jacobian_row(const particles::FluidParticles& f, const PairView& view, std::span<const std::uint8_t> free,
                  std::size_t i, std::vector<std::pair<std::size_t, double>>& row) {
  row.clear();
  if (free[i] == kLeftOut) return;
  if (free[i] == kFree) row.emplace_back(i, f.mass[i] * log_h_derivative(0.0, f.h[i]));
  for (std::size_t o = view.offsets[i]; o < view.offsets[i + 1]; ++o) {
    const std::size_t j = view.pairs[o], s = source_row(view, j);
    if (s >= view.n_fluid || free[s] != kFree) continue;
    const double d = f.mass[j] * log_h_derivative(distance(f, i, j), f.h[s]);
    if (d != 0.0) row.emplace_back(s, d);
  }
}

// The largest |rho_i / target_i - 1| and the sum of its squares over the rows whose density
// depends on a free h.
struct FitError {
  double worst = 0.0, squares = 0.0;
};
FitError fit_error(const particles::FluidParticles& f, const PairView& view, std::span<const double> rho,
                   std::span<const double> target, std::span<const std::uint8_t> free) {
  FitError e;
  std::vector<std::pair<std::size_t, double>> row;
  for (std::size_t i = 0; i < view.n_fluid; ++i) {
    jacobian_row(f, view, free, i, row);
    if (row.empty()) continue;
    const double r = 1.0 - rho[i] / target[i];
    e.worst = std::max(e.worst, std::abs(r));
    e.squares += r * r;
  }
  return e;
}

}  // namespace

void scatter_sums(const particles::FluidParticles& f, const PairView& view, std::vector<double>& sums) {
  sums.assign(view.n_fluid, 0.0);
  for (std::size_t i = 0; i < view.n_fluid; ++i) {
    double s = f.mass[i] * K::value(0.0, f.h[i]);
    for (std::size_t o = view.offsets[i]; o < view.offsets[i + 1]; ++o) {
      const std::size_t j = view.pairs[o];
      s += f.mass[j] * K::value(distance(f, i, j), row_h(f, view, j));
    }
    sums[i] = s;
  }
}

void mark_free_rows(const particles::FluidParticles& f, const PairView& view, std::span<const std::uint8_t> changed,
                    int rings, std::vector<std::uint8_t>& free) {
  const std::size_t n = view.n_fluid;
  free.assign(n, kFixed);
  for (std::size_t i = 0; i < n && i < changed.size(); ++i)
    if (changed[i]) free[i] = kFree;
  std::vector<std::uint8_t> next;
  for (int ring = 0; ring < rings; ++ring) {
    next = free;
    for (std::size_t i = 0; i < n; ++i) {
      if (free[i] != kFixed) continue;
      for (std::size_t o = view.offsets[i]; o < view.offsets[i + 1]; ++o) {
        const std::size_t j = view.pairs[o], s = source_row(view, j);
        if (s >= n || free[s] != kFree) continue;
        if (distance(f, i, j) < K::kSupport * std::max(f.h[i], f.h[s])) {
          next[i] = kFree;
          break;
        }
      }
    }
    free.swap(next);
  }
}

DensityFitStep fit_smoothing_lengths(particles::FluidParticles& f, const PairView& view, std::span<const double> rho,
                                     std::span<const double> target, std::span<const std::uint8_t> free,
                                     double lambda, double max_step) {
  const std::size_t n = view.n_fluid;
  DensityFitStep step;
  std::vector<std::ptrdiff_t> column(n, -1);
  for (std::size_t j = 0; j < n; ++j)
    if (free[j] == kFree) column[j] = static_cast<std::ptrdiff_t>(step.unknowns++);
  if (step.unknowns == 0) return step;

  // Rows of J scaled by 1 / target_i (relative density), with the relative residual.
  std::vector<Eigen::Triplet<double>> entries;
  std::vector<double> residual;
  std::vector<std::pair<std::size_t, double>> row;
  for (std::size_t i = 0; i < n; ++i) {
    jacobian_row(f, view, free, i, row);
    if (row.empty()) continue;
    const auto eq = static_cast<Eigen::Index>(residual.size());
    for (const auto& [j, d] : row) entries.emplace_back(eq, column[j], d / target[i]);
    residual.push_back(1.0 - rho[i] / target[i]);
    step.worst = std::max(step.worst, std::abs(residual.back()));
  }
  step.equations = residual.size();

  const auto m = static_cast<Eigen::Index>(step.equations), u = static_cast<Eigen::Index>(step.unknowns);
  Eigen::SparseMatrix<double> J(m, u);
  J.setFromTriplets(entries.begin(), entries.end());
  Eigen::SparseMatrix<double> damping(u, u);
  damping.setIdentity();
  const Eigen::SparseMatrix<double> normal = Eigen::SparseMatrix<double>(J.transpose() * J) + lambda * lambda * damping;
  const Eigen::VectorXd b = Eigen::Map<const Eigen::VectorXd>(residual.data(), m);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(normal);
  if (ldlt.info() != Eigen::Success) throw NumericalError("refine: the density fit's normal equations did not factor");
  const Eigen::VectorXd ds = ldlt.solve(J.transpose() * b);
  if (!ds.allFinite()) return step;  // no step: the caller's damping rises
  for (std::size_t j = 0; j < n; ++j)
    if (column[j] >= 0) f.h[j] *= std::exp(std::clamp(ds[column[j]], -max_step, max_step));
  return step;
}

DensityFitResult fit_density(particles::FluidParticles& f, const PairView& view, std::span<const double> target,
                             std::span<const std::uint8_t> free, const DensityFitSettings& s) {
  const std::size_t n = view.n_fluid;
  // What the candidate lists do not hold (private virtual-wall ghosts, with h_i): the given
  // density less the sums here, kept as it is through the fit.
  std::vector<double> sums;
  scatter_sums(f, view, sums);
  std::vector<double> rest(n), rho(n);
  for (std::size_t i = 0; i < n; ++i) rest[i] = f.rho[i] - sums[i];
  const std::vector<double> start(f.h.begin(), f.h.begin() + static_cast<std::ptrdiff_t>(n));
  const auto evaluate = [&] {
    scatter_sums(f, view, sums);
    for (std::size_t i = 0; i < n; ++i) rho[i] = sums[i] + rest[i];
    return fit_error(f, view, rho, target, free);
  };
  std::vector<double> kept;
  DensityFitResult result;
  FitError error = evaluate();
  result.before = error.worst;
  // Levenberg-Marquardt: a step that lowers the sum of squares is kept and the damping falls;
  // one that does not is undone and the damping rises.
  double lambda = s.lambda;
  for (int pass = 0; pass < s.passes && error.worst > s.tolerance; ++pass) {
    kept.assign(f.h.begin(), f.h.begin() + static_cast<std::ptrdiff_t>(n));
    result.unknowns = fit_smoothing_lengths(f, view, rho, target, free, lambda, s.max_step).unknowns;
    bool capped = false;
    for (std::size_t j = 0; j < n; ++j) {
      if (f.h[j] > s.max_growth * start[j]) f.h[j] = s.max_growth * start[j], capped = true;
      if (f.h[j] < start[j] / s.max_growth) f.h[j] = start[j] / s.max_growth, capped = true;
    }
    const FitError next = evaluate();
    result.passes = pass + 1;
    if (next.squares < error.squares) {  // false for a NaN too
      error = next;
      result.capped = result.capped || capped;
      lambda = std::max(lambda / 3.0, 1e-6);
    } else {
      std::copy(kept.begin(), kept.end(), f.h.begin());
      evaluate();
      lambda *= 4.0;
    }
  }
  result.after = error.worst;
  return result;
}

}  // namespace sphflood::refine
