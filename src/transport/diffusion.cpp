// Depth-weighted Cleary-Monaghan diffusion with sub-cycling under the positivity bound.
#include "sphflood/transport/diffusion.hpp"

#include <algorithm>
#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::transport {

PairMean pair_mean_from_name(const std::string& name) {
  if (name == "arithmetic") return PairMean::kArithmetic;
  if (name == "harmonic") return PairMean::kHarmonic;
  throw InputError("transport.pair_mean must be \"arithmetic\" or \"harmonic\" (got \"" + name + "\")");
}

Diffusion::Diffusion(int dim, PairMean mean, double safety) : dim_(dim), mean_(mean), safety_(safety) {
  if (!(safety > 0.0 && safety <= 1.0)) throw InputError("diffusion safety factor must be in (0, 1]");
}

template <int Dim>
void Diffusion::build_weights(const particles::FluidParticles& f, std::size_t n_fluid,
                              std::span<const double> diffusivity,
                              std::span<const std::size_t> offsets,
                              std::span<const std::uint32_t> pairs) {
  using K = kernels::CubicSpline<Dim>;
  weight_.assign(offsets[n_fluid], 0.0);
  row_sum_.assign(n_fluid, 0.0);
#pragma omp parallel for if (n_fluid > swe::kParallelMin) schedule(dynamic, 256)
  for (std::size_t i = 0; i < n_fluid; ++i) {
    const double ki = f.rho[i] * diffusivity[i];
    double sum = 0.0;
    for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
      const std::size_t j = pairs[o];
      if (j >= n_fluid) continue;  // ghosts carry C_i: no flux through walls
      const double dx = f.x[i] - f.x[j], dy = Dim == 2 ? f.y[i] - f.y[j] : 0.0;
      const double r2 = dx * dx + dy * dy;
      const double r = std::sqrt(r2);
      const double hi = f.h[i], hj = f.h[j];
      if (r <= 0.0 || (r >= 2.0 * hi && r >= 2.0 * hj)) continue;
      // x_ij . grad_bar W_ij = r * (W'(r, h_i) + W'(r, h_j)) / 2  (<= 0)
      const double xdw = 0.5 * r * (K::derivative(r, hi) + K::derivative(r, hj));
      const double h_bar = 0.5 * (hi + hj);
      const double F = -xdw / (r2 + 0.01 * h_bar * h_bar);
      const double kj = f.rho[j] * diffusivity[j];
      const double Kij = mean_ == PairMean::kArithmetic ? ki + kj
                                                        : (ki + kj > 0.0 ? 4.0 * ki * kj / (ki + kj) : 0.0);
      const double w = f.mass[j] / (f.rho[i] * f.rho[j]) * Kij * F;
      weight_[o] = w;
      sum += w;
    }
    row_sum_[i] = sum;
  }
}

DiffusionStats Diffusion::advance(particles::FluidParticles& f, std::size_t n_fluid,
                                  std::span<const double> diffusivity,
                                  std::span<const std::size_t> offsets,
                                  std::span<const std::uint32_t> pairs, double dt) {
  DiffusionStats stats;
  if (dt <= 0.0 || n_fluid == 0) return stats;
  if (dim_ == 1)
    build_weights<1>(f, n_fluid, diffusivity, offsets, pairs);
  else
    build_weights<2>(f, n_fluid, diffusivity, offsets, pairs);
  const double max_sum = *std::max_element(row_sum_.begin(), row_sum_.end());
  if (!(max_sum > 0.0)) return stats;
  stats.stable_dt = 1.0 / max_sum;
  stats.substeps = static_cast<int>(std::ceil(dt / (safety_ * stats.stable_dt)));
  const double tau = dt / stats.substeps;
  next_.resize(n_fluid);
  for (int k = 0; k < stats.substeps; ++k) {
#pragma omp parallel for if (n_fluid > swe::kParallelMin) schedule(static)
    for (std::size_t i = 0; i < n_fluid; ++i) {
      double flux = 0.0;
      for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
        const std::size_t j = pairs[o];
        if (j < n_fluid) flux += weight_[o] * (f.conc[j] - f.conc[i]);
      }
      next_[i] = f.conc[i] + tau * flux;
    }
    std::copy(next_.begin(), next_.end(), f.conc.begin());
  }
  return stats;
}

}  // namespace sphflood::transport
