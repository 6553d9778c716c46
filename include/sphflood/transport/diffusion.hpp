// Pollutant diffusion on the particles: the depth-weighted Cleary-Monaghan operator for
// isotropic D, a flux-corrected tensor operator for flow-aligned D, explicit sub-cycles under the
// directly computed positivity bound or backward Euler when that bound is far below the flow
// step [formulation §7.2-§7.6].
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <Eigen/SparseCore>

#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/swe/pair_loop.hpp"
#include "sphflood/transport/diffusivity.hpp"

namespace sphflood::transport {

// Pair coefficient K_ij from rho_i D_i and rho_j D_j [formulation §7.2].
enum class PairMean {
  kArithmetic,  // "arithmetic": K_ij = rho_i D_i + rho_j D_j
  kHarmonic,    // "harmonic": K_ij = 4 rho_i D_i rho_j D_j / (rho_i D_i + rho_j D_j), for jumps in D
};
PairMean pair_mean_from_name(const std::string& name);

enum class DiffusionOperator {
  // "isotropic": Cleary-Monaghan pair form (§7.2); monotone; needs D_L = D_T.
  kIsotropic,
  // "tensor": D_i = lambda_i I + R_i (lambda the smaller eigenvalue, R of rank one along the
  // flow); the isotropic part by Cleary-Monaghan, the rank-one part by flux-corrected transport
  // (§7.5): low order = Espanol-Revenga pair weights clipped at zero (monotone for any
  // anisotropy, but too much transverse diffusion), high order = Biriukov-Price
  // two-first-derivatives form (consistent for any tensor), antidiffusive pair fluxes limited by
  // Zalesak's limiter against the neighbours' old and low-order values.
  kTensor,
  // "auto": isotropic when the model's D is isotropic, tensor otherwise.
  kAuto,
};
DiffusionOperator diffusion_operator_from_name(const std::string& name);
std::string to_string(DiffusionOperator op);

enum class DiffusionStepping {
  kExplicit,  // "explicit": always sub-cycle under the positivity bound
  kImplicit,  // "implicit": always backward Euler (conjugate gradients)
  kAuto,      // "auto": explicit up to `implicit_above` sub-steps per flow step, implicit beyond
};
DiffusionStepping diffusion_stepping_from_name(const std::string& name);

struct DiffusionSettings {
  int dim = 2;
  DiffusionOperator op = DiffusionOperator::kAuto;
  PairMean mean = PairMean::kArithmetic;
  DiffusionStepping stepping = DiffusionStepping::kAuto;
  int implicit_above = 50;       // sub-steps per flow step beyond which auto goes implicit
  double safety = 0.9;           // explicit sub-step = safety / max_i sum_j w_ij
  double cg_tolerance = 1e-12;   // relative residual of the implicit solve
  int cg_max_iterations = 2000;
  // Divide out the operators' lattice bias of D (isotropic: pair-sum normalisation; tensor:
  // corrected gradient of the high-order flux; see build_pairs).
  bool lattice_correction = true;
};

struct DiffusionStats {
  bool implicit = false;      // the last call used backward Euler
  bool tensor = false;        // the last call used the flux-corrected tensor operator
  int substeps = 0;           // explicit sub-steps of the last call (1 when implicit)
  double stable_dt = 0.0;     // s, the positivity bound 1 / max_i sum_j w_ij of the last call
  int cg_iterations = 0;      // conjugate-gradient iterations of the last implicit call
  double cg_residual = 0.0;   // its relative residual
  // kg of pollutant added by the round-off guard of the implicit update (values beyond the old
  // extrema by the solver tolerance are clamped back); part of the run's mass balance.
  double clamp_mass = 0.0;
  // The same for species 1, 2, ... (FluidParticles::species_conc); empty for one pollutant.
  std::vector<double> species_clamp_mass;
  // Flux-corrected sub-steps: particle sub-steps (fluid particles times sub-steps) and those of
  // them whose limiter pair loops were skipped (C uniform over the particle and its partners'
  // partners: the update is then exactly C_i, see explicit_tensor_step).
  long limiter_rows = 0, quiet_rows = 0;
};

// DC_i/Dt = (1/rho_i) div(rho D grad C) on the particles, with positions, rho and h frozen over
// the flow step. Every pair exchange m_i dC_i = -m_j dC_j is antisymmetric, so the pollutant mass
// sum_i (m_i / rho_w) C_i is conserved to round-off; every update is bounded by the old local
// extrema, so no negative C ever appears.
//
// Pairs come from the flow solver's CSR neighbour lists over all rows (fluid first, then ghosts).
// `row_source[r]` names the fluid particle whose C row r carries as a real neighbour: r itself for
// fluid rows, the original for a periodic image, -1 for a wall ghost (walls carry no flux).
// For each fluid row i, its candidates within either support (0 < r_ij < 2 max(h_i, h_j)) at
// index[offsets[i] .. offsets[i] + count[i]), in candidate order, and at the same slots of
// `gradient` the mean kernel-gradient factor 0.5 (W'(r_ij, h_i) + W'(r_ij, h_j)) / r_ij (<= 0):
// the pair's grad_bar W_ij is that factor times x_i - x_j.
using CandidatePairs = swe::SupportPairsView;

class Diffusion {
 public:
  explicit Diffusion(DiffusionSettings settings);

  const DiffusionSettings& settings() const { return s_; }

  // The pairs: `offsets` the CSR row starts of the flow solver's neighbour lists, and `pairs`
  // the candidates the force pass found within either support for the same positions and h
  // (swe::SweSolver::support_pairs(), kept with SweParameters::keep_within).
  // Throws NumericalError when the lists are shorter than the rows.
  DiffusionStats advance(particles::FluidParticles& f, std::size_t n_fluid,
                         const DiffusivityField& d, std::span<const std::size_t> offsets,
                         std::span<const std::int32_t> row_source, double dt, const CandidatePairs& pairs);

 private:
  template <int Dim, bool Tensor>
  void build_pairs(const particles::FluidParticles& f, std::size_t n_fluid,
                   const DiffusivityField& d, std::span<const std::size_t> offsets,
                   std::span<const std::int32_t> row_source, const CandidatePairs& pairs);
  // build_pairs' steps (diffusion_pairs.cpp): the arrays sized, the per-row set-up, the first
  // pass over the pairs (with the lattice factors of each row) and the second.
  template <bool Tensor>
  void fit_pair_arrays(std::size_t n, std::size_t rows, std::size_t entries);
  template <int Dim, bool Tensor>
  void set_up_rows(const particles::FluidParticles& f, std::size_t n, const DiffusivityField& d,
                   std::span<const std::int32_t> row_source);
  template <int Dim, bool Tensor>
  void first_pass(std::size_t n, std::span<const std::size_t> offsets, std::span<const std::int32_t> row_source,
                  const CandidatePairs& pairs);
  template <int Dim, bool Tensor>
  void row_factors(std::size_t i, std::size_t count, const double* sn, const double* sxx, const double* sxy,
                   const double* syy);
  template <bool Tensor>
  void second_pass(const particles::FluidParticles& f, std::size_t n, std::span<const std::size_t> offsets);
  template <bool Tensor>
  void store_weights(std::size_t n, std::span<const std::size_t> offsets);
  void store_weights(std::size_t n, std::span<const std::size_t> offsets, bool tensor);
  void explicit_substeps(const particles::FluidParticles& f, std::vector<double>& c, std::size_t n,
                         std::span<const std::size_t> offsets, double tau, bool tensor, DiffusionStats& stats);
  void explicit_isotropic_step(std::vector<double>& c, std::size_t n, std::span<const std::size_t> offsets,
                               double tau, bool first);
  // One flux-corrected sub-step; returns the particles whose limiter loops it skipped (quiet).
  template <int Dim>
  std::size_t explicit_tensor_step(const particles::FluidParticles& f, std::vector<double>& c, std::size_t n,
                                   std::span<const std::size_t> offsets, double tau, bool first);
  // Its three loops: the low-order update, the limiter's factors (returns the quiet
  // particles), the limited update.
  template <int Dim>
  void low_order_step(const particles::FluidParticles& f, const std::vector<double>& c, std::size_t n,
                      std::span<const std::size_t> offsets, double tau, bool first);
  std::size_t limiter_factors(std::size_t n, std::span<const std::size_t> offsets, double tau);
  void limited_update(std::size_t n, std::span<const std::size_t> offsets);
  void implicit_step(const particles::FluidParticles& f, std::vector<double>& c, std::size_t n,
                     std::span<const std::size_t> offsets, double tau, DiffusionStats& stats);
  // One more species over dt with the weights and the stepping `plan` chose for species 0;
  // returns the implicit guard's kg.
  double diffuse_species(const particles::FluidParticles& f, std::vector<double>& conc, std::size_t n,
                         std::span<const std::size_t> offsets, double dt, bool tensor, const DiffusionStats& plan);

  using RowMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor>;
  DiffusionSettings s_;
  RowMatrix matrix_;  // backward-Euler system, storage reused across calls
  // Every array below is sized once and reused: no allocation in the step loop once the
  // particle and pair counts stop growing.
  // Per row r of the flow solver's rows (fluid, ghosts, buffer rows), once per call: what the
  // pair loop reads of a neighbour, together (one cache line instead of one per array). h and
  // the values after it are those of the fluid particle q the row carries (row_source[r], or r
  // itself for a wall ghost); rd and RowKr are 0 for a wall ghost.
  struct alignas(64) RowData {
    double x, y;            // position of the row itself
    double h;               // h_q
    double volume;          // m_q / rho_q
    double rd;              // rho_q D_q (isotropic) or rho_q lambda_q (tensor)
    double kxx, kxy, kyy;   // rho_q R_q (tensor only)
  };
  std::vector<RowData> row_data_;
  // The pairs of fluid row i, entries offsets[i] .. row_end_[i] of its CSR segment, one per
  // candidate within reach of i or j: the flux partner p = row_source[j] when p >= 0 and p != i,
  // else i itself with zero weights and gradient (a wall ghost, or i's own periodic image).
  std::vector<std::size_t> row_end_;
  std::vector<std::int32_t> partner_;  // p
  std::vector<double> weight_;         // a_ij >= 0, symmetric: m_i dC_i = tau sum_o a_o (C_p - C_i);
                                       // before normalisation unless store_weights ran
  std::vector<double> gdx_, gdy_;      // grad_bar W_ij = g_ij (x_i - x_j): its components (tensor only)
  std::vector<double> aniso_;          // the clipped rank-one part of weight_ (tensor only)
  std::vector<double> row_sum_;        // sum_o a_o / m_i (the positivity bound is its inverse)
  std::vector<double> inv_mass_;       // 1 / m_i (isotropic operator only)
  // The first sub-step's pair sums, formed in build_pairs' second pass with the final weights
  // (they need no tau): sum_j a_ij (C_j - C_i) and the gradient sum of G_i.
  std::vector<double> first_flux_, first_gx_, first_gy_;
  std::vector<double> corr_xx_, corr_xy_, corr_yy_;  // tensor: gradient correction M_i
  std::vector<double> rd_;             // rho_i D_i (isotropic) or rho_i lambda_i (tensor)
  std::vector<double> rxx_, rxy_, ryy_;  // tensor split D_i = lambda_i I + R_i: R_i
  // Per fluid particle, together: what the pair loops read of a partner in one cache line. C
  // and m (set in build_pairs for the first sub-step), the lattice normalisation 1 / N_i of the
  // isotropic operator (build_pairs), and in a flux-corrected sub-step C^L, q / rho and the
  // larger and smaller of C and C^L (the limiter's local extrema).
  struct alignas(64) Node {
    double c, m, norm, low, qx, qy, hi, lo;
  };
  std::vector<Node> node_;
  // Zalesak's R+ and R- per fluid particle, written by the loop that reads node_ and read by
  // the last loop of a flux-corrected sub-step.
  struct alignas(16) Limit {
    double plus, minus;
  };
  std::vector<Limit> limit_;
  // Per fluid particle, 1 where some partner's C differs from its own (set by the loop that forms
  // the sub-step's pair sums): the limiter skips a particle with no such partner whose partners
  // have none either.
  std::vector<std::uint8_t> varies_;
  std::vector<std::uint8_t> calm_;  // 1 where the limiter skipped the particle (quiet)
  // Work arrays.
  std::vector<double> conc_, next_, anti_, bound_lo_, bound_hi_;
};

}  // namespace sphflood::transport
