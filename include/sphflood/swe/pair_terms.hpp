// The physics of one pair (i, j) of the shallow-water force pass [formulation §2.2-2.5], one
// named function per term, each written once for fluid neighbours and wall ghosts alike. The
// force pass (src/swe/forces.cpp, ForceTerms) adds them up; they are inline, so the compiler
// folds them into its pair loop.
#pragma once

#include <algorithm>
#include <cmath>

#include "sphflood/core/types.hpp"

namespace sphflood::swe {

// One particle of a pair as the pair terms see it: a fluid row, an image or a wall ghost.
struct PairSide {
  double u = 0.0, v = 0.0;  // velocity (m/s)
  double depth = 0.0;       // d (m)
  double speed = 0.0;       // signal speed sqrt(g d) + |v| (m/s)
  double pressure = 0.0;    // g / (2 rho_w Omega) of the variational form; 0 in the balanced form
  double mass = 0.0;        // m (kg)
  double h = 0.0;           // smoothing length (m)
  double guard = 0.0;       // the clumping guard's length: h, or the particle spacing (splitting)
  double volume = 0.0;      // m / rho
};

// One pair's geometry: x_ij = x_i - x_j = (dx, dy), r^2 and r = |x_ij|, and the kernel-gradient
// factors dw = W'(r, h) / r for h_i and h_j (grad_i W_ij(h) = dw x_ij; 0 beyond that support).
struct PairGeometryTerms {
  double dx = 0.0, dy = 0.0, r2 = 0.0, r = 0.0, dwi = 0.0, dwj = 0.0;
};

// Velocity differences below this (m/s) are round-off, not a flow feature: they keep their
// whole jump (first-order Lax-Friedrichs), so that the dissipation damps them instead of MUSCL
// cancelling it and leaving a still lake's shore mode undamped.
inline constexpr double kMusclThreshold = 1e-5;

// minmod(s / d) d without the division: s clamped between 0 and d (the minmod limiter
// psi(r) = max(0, min(1, r)) [SWE-SPHysics limiter_minmod.f]).
[[gnu::always_inline]] inline double limited(double s, double d) { return d > 0.0 ? std::clamp(s, 0.0, d) : std::clamp(s, d, 0.0); }

// MUSCL jump of one velocity component across the pair (i right, j left) [§2.4], slope_i =
// grad phi_i . x_ij: in smooth regions (psi = 1) the reconstructed states meet and the jump
// vanishes; at a discontinuity (psi = 0) the whole difference phi_i - phi_j remains.
[[gnu::always_inline]] inline double muscl_jump(double phi_i, double phi_j, double slope_i, double slope_j) {
  const double diff = phi_i - phi_j;
  if (std::abs(diff) <= kMusclThreshold) return diff;  // round-off: damped, not reconstructed
  const double right = phi_i - 0.5 * limited(slope_i, diff);
  const double left = phi_j + 0.5 * limited(slope_j, diff);
  return right - left;
}

// Pi_ij of Lax-Friedrichs [§2.3; Ata & Soulaimani 2005], w = x_ij . (jump of v across the pair):
// -c_bar w / (rho_bar sqrt(r^2 + eta^2)), c_bar the larger signal speed, rho_bar = rho_w d_bar.
[[gnu::always_inline]] inline double lax_friedrichs(const PairSide& i, const PairSide& j, const PairGeometryTerms& g, double w,
                             double eta2) {
  const double c_bar = std::max(i.speed, j.speed);
  const double rho_bar = 0.5 * kWaterDensity * (i.depth + j.depth);
  return -c_bar * w / (rho_bar * std::sqrt(g.r2 + eta2));
}

// Pi_ij of Monaghan's artificial viscosity, linear term [§2.3; Monaghan 1994]: only for
// approaching pairs (w < 0), -alpha c_bar mu / rho_bar with mu = h_bar w / (r^2 + eta^2).
[[gnu::always_inline]] inline double monaghan(const PairSide& i, const PairSide& j, const PairGeometryTerms& g, double w, double eta2,
                       double alpha) {
  if (!(w < 0.0)) return 0.0;
  const double c_bar = std::max(i.speed, j.speed);
  const double rho_bar = 0.5 * kWaterDensity * (i.depth + j.depth);
  const double mu = 0.5 * (i.h + j.h) * w / (g.r2 + eta2);
  return -alpha * c_bar * mu / rho_bar;
}

// The coefficient of x_ij in t_i from the depth gradient and Pi_ij [§2.2]:
// m_j [(g/(2 rho_w Omega_i) + Pi_ij/2) dw_i + (g/(2 rho_w Omega_j) + Pi_ij/2) dw_j].
[[gnu::always_inline]] inline double pair_force(const PairSide& i, const PairSide& j, const PairGeometryTerms& g, double pi_ij) {
  return j.mass * ((i.pressure + 0.5 * pi_ij) * g.dwi + (j.pressure + 0.5 * pi_ij) * g.dwj);
}

// The depth-gradient part of pair_force alone (the blended form takes it out for its balanced
// acceleration): m_j (g/(2 rho_w Omega_i) dw_i + g/(2 rho_w Omega_j) dw_j).
[[gnu::always_inline]] inline double depth_force(const PairSide& i, const PairSide& j, const PairGeometryTerms& g) {
  return j.mass * (i.pressure * g.dwi + j.pressure * g.dwj);
}

// Clumping guard, to be subtracted from the coefficient of x_ij: a pair closer than
// r_c = factor (l_i + l_j) / 2 repels with g d_bar (1 - r / r_c)^2 / r_c, mass-weighted
// (2 m_j / (m_i + m_j)) so that momentum is conserved. The balanced form exerts no force on a
// pair at equal surface level however close; without the guard particles at dam-break fronts
// on real terrain collapse onto each other until h -> 0. Undisturbed lattices (r >= 0.83 h)
// never come this close.
[[gnu::always_inline]] inline double clumping_guard(const PairSide& i, const PairSide& j, const PairGeometryTerms& g, double factor) {
  const double rc = factor * 0.5 * (i.guard + j.guard);
  if (!(g.r < rc)) return 0.0;
  const double q = 1.0 - g.r / rc;
  const double d_bar = 0.5 * (i.depth + j.depth);
  return 2.0 * j.mass / (i.mass + j.mass) * kGravity * d_bar * q * q / (rc * g.r);
}

// The continuity rate's pair term [§2.5]: V_j (v_i - v_j) . grad_i W_ij(h_i).
[[gnu::always_inline]] inline double continuity(const PairSide& i, const PairSide& j, const PairGeometryTerms& g) {
  const double du = i.u - j.u, dv = i.v - j.v;
  return j.volume * g.dwi * (du * g.dx + dv * g.dy);
}

}  // namespace sphflood::swe
