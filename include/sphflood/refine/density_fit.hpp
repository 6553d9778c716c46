// Smoothing lengths that give back the SPH density a split or merge disturbed [formulation §1.4, §6].
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sphflood/neighbors/neighbor_list.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::refine {

// The solver's rows and neighbour candidates as the fit reads them: fluid rows first, then
// ghost rows, ghost k (row n_fluid + k) the image of fluid row ghost_source[k] with its h; rows
// after the ghosts (open-boundary buffers) keep their h. Candidate lists as SweSolver's (CSR).
struct PairView {
  std::size_t n_fluid = 0;
  std::span<const std::size_t> offsets;
  std::span<const neighbors::Index> pairs;
  std::span<const std::uint32_t> ghost_source;
};

// Scatter density rho_i = sum_j m_j W(r_ij, h_j) [formulation §1.4]: a split replaces the
// parent's kernel by its daughters' and changes the density of every particle within reach,
// the daughters' own included (by up to 25 % beside square daughters of h / 2), so that still
// water sees a surface step and moves. The density fit chooses the smoothing lengths of the
// free rows so that every density within reach returns to its target (the surface before the
// split). Masses, positions, velocities and concentrations are untouched, so the fit conserves
// water, momentum and pollutant exactly. [After the density-preserving particle refinement of
// Feldman & Bonet 2007, IJNME 72:295, who choose the daughters to minimise the change of the
// density field; here the smoothing lengths meet it at the particles.]

// The roles of the rows in the fit: an unknown h whose density is an equation (kFree), a fixed
// h whose density is an equation where it depends on a free h (kFixed), or left out.
inline constexpr std::uint8_t kFixed = 0, kFree = 1, kLeftOut = 2;

// The roles: kFree for every fluid row marked in `changed` and every fluid row within reach
// (r < 2 max(h_i, h_j)) of a free one, `rings` times over; kFixed for the others.
void mark_free_rows(const particles::FluidParticles& f, const PairView& view, std::span<const std::uint8_t> changed,
                    int rings, std::vector<std::uint8_t>& roles);

// The scatter sums sum_j m_j W(r_ij, h_j) of the fluid rows over the view's candidates (a ghost
// with its source's h), self term included.
void scatter_sums(const particles::FluidParticles& f, const PairView& view, std::vector<double>& sums);

// One damped Gauss-Newton step on s_j = log h_j of the free rows:
//   min_ds  sum_i (1 - (rho_i + sum_j J_ij ds_j) / target_i)^2 + lambda^2 sum_j ds_j^2,
//   J_ij = d rho_i / d s_j = m_j h_j dW(r_ij, h_j)/dh_j   (ghost images count for their source),
// over the rows i of role kFree or kFixed whose density depends on a free h, solved by Eigen's
// sparse Cholesky (LDL^T) of the normal equations. A common scale of every h leaves the density
// nearly unchanged (the kernels are normalised): the system is nearly singular in that mode,
// which lambda damps. `rho` is the scatter density at the current h; |ds| <= max_step.
struct DensityFitStep {
  double worst = 0.0;          // largest |rho_i / target_i - 1| before the step, over the rows
  std::size_t unknowns = 0;    // free rows
  std::size_t equations = 0;   // rows whose density depends on a free h
};
DensityFitStep fit_smoothing_lengths(particles::FluidParticles& f, const PairView& view, std::span<const double> rho,
                                     std::span<const double> target, std::span<const std::uint8_t> roles,
                                     double lambda, double max_step);

// Levenberg-Marquardt on fit_smoothing_lengths: a step that lowers the sum of squared relative
// errors is kept and the damping falls threefold, one that does not is undone and the damping
// rises fourfold; until the largest relative error is below `tolerance` or after `passes` steps.
// The densities between steps are the scatter sums here plus what f.rho held beyond them at
// the start (the private ghosts of virtual walls, with h_i). No h leaves [h / max_growth,
// max_growth h] of its value at the start: the candidate lists reach 2 margin h (max_growth:
// the solver's search margin), and a fit that needed more is run again on lists rebuilt for the
// new h (`capped`). Sets only f.h of the free rows.
struct DensityFitSettings {
  double lambda = 0.01;
  double max_step = 0.5;
  double tolerance = 1e-7;
  int passes = 30;
  double max_growth = 1.3;
  // A round of the caller whose fit ends above this is run again (after a rebuild).
  double round_tolerance = 1e-4;
};
struct DensityFitResult {
  double before = 0.0, after = 0.0;  // largest relative density error before and after
  int passes = 0;                    // steps tried
  std::size_t unknowns = 0;
  bool capped = false;               // some h reached the growth bound
};
DensityFitResult fit_density(particles::FluidParticles& f, const PairView& view, std::span<const double> target,
                             std::span<const std::uint8_t> roles, const DensityFitSettings& settings);

}  // namespace sphflood::refine
