// Cubic B-spline (M4) smoothing kernel in 1-D and 2-D, support 2h [formulation §1.1].
#pragma once

#include <algorithm>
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

  // The dimensionless shapes f(q) and f'(q): W = norm(h) f(r/h), W' = norm(h) / h f'(r/h).
  // Branch-free (both pieces are evaluated and one is selected; (2 - q) is clamped at 0, so
  // q >= 2 gives exactly 0): in the pair loops q falls on either side of 1 and 2 in no
  // predictable pattern. The values are those of value() and derivative() bit for bit apart
  // from the normalisation.
  static Real shape(Real q) {
    const Real s = std::max(Real(2.0) - q, Real(0.0));
    const Real inner = 1.0 - 1.5 * q * q + 0.75 * q * q * q, outer = 0.25 * s * s * s;
    return q < 1.0 ? inner : outer;
  }
  static Real shape_derivative(Real q) {
    const Real s = std::max(Real(2.0) - q, Real(0.0));
    const Real inner = -3.0 * q + 2.25 * q * q, outer = -0.75 * s * s;
    return q < 1.0 ? inner : outer;
  }

  // W and W' at one fixed h with 1/h and both normalisations computed once: the pair loops
  // evaluate many r at the same h, and value()/derivative() spend three divisions per call.
  // Equal to them up to round-off (a multiplication by 1/h instead of a division by h).
  struct AtH {
    Real inv_h, w_scale, dw_scale;
    explicit AtH(Real h)
        : inv_h(1.0 / h), w_scale(kSigma * (Dim == 1 ? inv_h : inv_h * inv_h)), dw_scale(w_scale * inv_h) {}
    Real value(Real r) const { return w_scale * shape(r * inv_h); }
    Real derivative(Real r) const { return dw_scale * shape_derivative(r * inv_h); }
  };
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
