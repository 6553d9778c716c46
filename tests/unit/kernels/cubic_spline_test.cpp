// Typed tests of the cubic spline in 1-D and 2-D: normalisation, gradient sum, positivity, support.
#include <gtest/gtest.h>

#include <cmath>

#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using sphflood::Real;
using sphflood::kernels::CubicSpline;

template <class K>
class KernelTest : public ::testing::Test {};

using Kernels = ::testing::Types<CubicSpline<1>, CubicSpline<2>>;
TYPED_TEST_SUITE(KernelTest, Kernels);

// Integral of W over its support by the composite midpoint rule in r (exact measure r^{d-1}).
template <class K>
Real integral(Real h, int steps) {
  const Real dr = K::kSupport * h / steps;
  Real sum = 0.0;
  for (int k = 0; k < steps; ++k) {
    const Real r = (k + 0.5) * dr;
    const Real measure = K::kDim == 1 ? 2.0 : 2.0 * sphflood::kPi * r;  // both sides / ring
    sum += K::value(r, h) * measure * dr;
  }
  return sum;
}

TYPED_TEST(KernelTest, IntegratesToOne) {
  for (Real h : {0.1, 1.0, 7.3}) {
    // Midpoint rule error with 20000 steps is ~1e-9 relative for this piecewise cubic.
    EXPECT_NEAR(integral<TypeParam>(h, 20000), 1.0, 1e-8) << "h = " << h;
  }
}

TYPED_TEST(KernelTest, NonNegativeAndCompact) {
  const Real h = 1.3;
  for (int k = 0; k <= 1000; ++k) {
    const Real r = 3.0 * h * k / 1000.0;
    EXPECT_GE(TypeParam::value(r, h), 0.0);
    EXPECT_LE(TypeParam::derivative(r, h), 0.0);
    if (r >= 2.0 * h) {
      EXPECT_EQ(TypeParam::value(r, h), 0.0);
      EXPECT_EQ(TypeParam::derivative(r, h), 0.0);
    }
  }
}

TYPED_TEST(KernelTest, DerivativeMatchesFiniteDifference) {
  const Real h = 0.8;
  for (Real r : {0.1, 0.5, 0.79, 0.81, 1.2, 1.5}) {
    const Real eps = 1e-6;
    const Real fd = (TypeParam::value(r + eps, h) - TypeParam::value(r - eps, h)) / (2 * eps);
    EXPECT_NEAR(TypeParam::derivative(r, h), fd, 1e-6 * std::abs(TypeParam::norm(h)));
  }
}

TYPED_TEST(KernelTest, GradientSumVanishesOnLattice) {
  // On a regular lattice with h = 1.2 dx, sum_j V_j grad W_ij is zero by symmetry at a lattice
  // point, and sum_j V_j W_ij is close to 1 (lattice quadrature of the kernel).
  const Real dx = 1.0, h = 1.2 * dx;
  const int n = 4;
  Real gx = 0.0, gy = 0.0, sum = 0.0;
  for (int a = -n; a <= n; ++a)
    for (int b = (TypeParam::kDim == 2 ? -n : 0); b <= (TypeParam::kDim == 2 ? n : 0); ++b) {
      const Real x = a * dx, y = b * dx;
      const Real r = std::hypot(x, y);
      const Real V = TypeParam::kDim == 2 ? dx * dx : dx;
      sum += V * TypeParam::value(r, h);
      if (r > 0) {
        // grad_i W_ij with x_ij = x_i - x_j = -(x, y)
        gx += V * TypeParam::derivative(r, h) * (-x) / r;
        gy += V * TypeParam::derivative(r, h) * (-y) / r;
      }
    }
  EXPECT_NEAR(gx, 0.0, 1e-14);
  EXPECT_NEAR(gy, 0.0, 1e-14);
  // Measured: 1-D 1.0000, 2-D 0.9978 at h = 1.2 dx; 1 % is the accepted lattice error.
  EXPECT_NEAR(sum, 1.0, 1e-2);
}

TEST(CubicSpline, SelfValuesMatchFormulation) {
  // Formulation §1.1: W(0, h) = 10 / (7 pi h^2) in 2-D and 2 / (3 h) in 1-D.
  EXPECT_NEAR(CubicSpline<2>::value(0.0, 2.0), 10.0 / (7.0 * sphflood::kPi * 4.0), 1e-15);
  EXPECT_NEAR(CubicSpline<1>::value(0.0, 2.0), 2.0 / 6.0, 1e-15);
}

}  // namespace
