// Cubic B-spline (M4) smoothing kernel in 1-D and 2-D, support 2h [formulation §1.1].
#pragma once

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

using CubicSpline1D = CubicSpline<1>;
using CubicSpline2D = CubicSpline<2>;

}  // namespace sphflood::kernels
