// Manning bed friction S_f = c |v| v, taken fully implicit (backward Euler) over a kick.
#pragma once

#include <algorithm>
#include <cmath>

#include "sphflood/core/types.hpp"

namespace sphflood::integrate {

// The coefficient c = g n^2 / max(d, d_min)^(4/3) of S_f = c |v| v [formulation §2.2]; 0 on a
// frictionless bed (n = 0). The depth floor keeps c finite at a drying front.
inline double manning_coefficient(double n, double depth, double depth_min) {
  return n > 0.0 ? kGravity * n * n / std::pow(std::max(depth, depth_min), 4.0 / 3.0) : 0.0;
}

// Backward Euler over tau: v = v* - tau c |v| v has |v| = 2 |v*| / (1 + sqrt(1 + 4 tau c |v*|)),
// so v = v* times this factor. It lies in (0, 1]: unconditionally stable, never reverses the
// flow, and exact in steady uniform flow.
inline double implicit_friction_factor(double c, double tau, double speed) {
  return 2.0 / (1.0 + std::sqrt(1.0 + 4.0 * tau * c * speed));
}

// v <- v implicit_friction_factor(c, tau, |v|); nothing on a frictionless bed.
inline void apply_implicit_friction(double c, double tau, double& u, double& v) {
  if (c <= 0.0) return;
  const double factor = implicit_friction_factor(c, tau, std::sqrt(u * u + v * v));
  u *= factor;
  v *= factor;
}

}  // namespace sphflood::integrate
