// Cubic B-spline (M4) smoothing kernel in 1-D and 2-D, support 2h [formulation §1.1].
#pragma once

#include <cmath>

#include "sphflood/core/types.hpp"

namespace sphflood::kernels {

// W(q, h) = sigma_d / h^d * { 1 - 1.5 q^2 + 0.75 q^3   (0 <= q < 1)
//                           { 0.25 (2 - q)^3           (1 <= q < 2)
//                           { 0                        (q >= 2)
// with sigma_1 = 2/3 and sigma_2 = 10/(7 pi) [Monaghan 1992; SWE-SPHysics kernel_cubic_2D.f].
template <int Dim>
struct CubicSpline {
  static_assert(Dim == 1 || Dim == 2, "sphflood kernels exist in 1-D and 2-D");

  static constexpr int kDim = Dim;
  static constexpr Real kSupport = 2.0;  // support radius in units of h
  static constexpr Real kSigma = Dim == 1 ? 2.0 / 3.0 : 10.0 / (7.0 * kPi);

  static constexpr Real norm(Real h) { return Dim == 1 ? kSigma / h : kSigma / (h * h); }

  // Kernel value W(r, h).
  static Real value(Real r, Real h) {
    const Real q = r / h;
    if (q >= 2.0) return 0.0;
    if (q < 1.0) return norm(h) * (1.0 - 1.5 * q * q + 0.75 * q * q * q);
    const Real s = 2.0 - q;
    return norm(h) * 0.25 * s * s * s;
  }

  // Radial derivative W'(r, h) = dW/dr (<= 0); the gradient is W'(r, h) * x_ij / r_ij.
  static Real derivative(Real r, Real h) {
    const Real q = r / h;
    if (q >= 2.0) return 0.0;
    const Real scale = norm(h) / h;
    if (q < 1.0) return scale * (-3.0 * q + 2.25 * q * q);
    const Real s = 2.0 - q;
    return scale * (-0.75 * s * s);
  }
};

// Lattice sum S_d(kappa) = sum over the unit lattice Z^d of W(|k|, kappa): the SPH density of
// particles of unit volume on a regular lattice with h = kappa dx is rho = (m / V) S_d(kappa).
// It is 1.0018 in 1-D and 0.9978 in 2-D at kappa = 1.2, so particle masses m = rho_target V /
// S_d(kappa) give the requested depth exactly on the initial lattice, with h = h0.
template <int Dim>
Real lattice_sum(Real kappa) {
  const int n = static_cast<int>(2.0 * kappa) + 1;
  Real sum = 0.0;
  for (int a = -n; a <= n; ++a)
    for (int b = (Dim == 2 ? -n : 0); b <= (Dim == 2 ? n : 0); ++b)
      sum += CubicSpline<Dim>::value(std::sqrt(Real(a * a + b * b)), kappa);
  return sum;
}

using CubicSpline1D = CubicSpline<1>;
using CubicSpline2D = CubicSpline<2>;

}  // namespace sphflood::kernels
