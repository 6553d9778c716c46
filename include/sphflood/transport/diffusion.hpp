// Pollutant diffusion on the particles: depth-weighted Cleary-Monaghan operator, explicit
// sub-cycles under the directly computed positivity bound [formulation §7.2, §7.5, §7.6].
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::transport {

// Pair coefficient K_ij from rho_i D_i and rho_j D_j [formulation §7.2].
enum class PairMean {
  kArithmetic,  // "arithmetic": K_ij = rho_i D_i + rho_j D_j
  kHarmonic,    // "harmonic": K_ij = 4 rho_i D_i rho_j D_j / (rho_i D_i + rho_j D_j), for jumps in D
};
PairMean pair_mean_from_name(const std::string& name);

struct DiffusionStats {
  int substeps = 0;          // explicit sub-steps used in the last call
  double stable_dt = 0.0;    // s, the positivity bound 1 / max_i sum_j w_ij
};

// Isotropic diffusion DC_i/Dt = sum_j (m_j / (rho_i rho_j)) K_ij (C_j - C_i) F_ij with
// F_ij = -(x_ij . grad_bar W_ij) / (r_ij^2 + eta_ij^2) >= 0, grad_bar W_ij the mean of the
// gradients with h_i and h_j and eta_ij = 0.1 (h_i + h_j) / 2. Every pair weight is non-negative
// and the exchange m_i dC_i = -m_j dC_j is antisymmetric, so explicit Euler steps of at most
// 1 / max_i sum_j w_ij conserve the pollutant mass sum_i (m_i / rho_w) C_i and never create a
// new extremum (hence never a negative C). Ghost rows carry C_i and contribute nothing.
class Diffusion {
 public:
  Diffusion(int dim, PairMean mean, double safety = 0.9);

  // Advances C over dt with positions, rho and h frozen, in as many equal sub-steps as the
  // positivity bound requires. `diffusivity` holds D_i (m^2/s) per fluid particle; the pairs
  // are the solver's neighbour lists (CSR over all rows, fluid first).
  DiffusionStats advance(particles::FluidParticles& f, std::size_t n_fluid,
                         std::span<const double> diffusivity, std::span<const std::size_t> offsets,
                         std::span<const std::uint32_t> pairs, double dt);

 private:
  template <int Dim>
  void build_weights(const particles::FluidParticles& f, std::size_t n_fluid,
                     std::span<const double> diffusivity, std::span<const std::size_t> offsets,
                     std::span<const std::uint32_t> pairs);

  int dim_;
  PairMean mean_;
  double safety_;
  std::vector<double> weight_;       // w_ij per CSR entry (0 for ghosts)
  std::vector<double> row_sum_;      // sum_j w_ij
  std::vector<double> next_;         // C after a sub-step
};

}  // namespace sphflood::transport
