// Tests of erfcx, the tail-accurate erf difference and the Gauss-Legendre rules.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sphflood/core/types.hpp"
#include "sphflood/verify/special_functions.hpp"

namespace {

using sphflood::kPi;
using sphflood::verify::erf_difference;
using sphflood::verify::erfcx;
using sphflood::verify::gauss_legendre;

TEST(Erfcx, MatchesExtendedPrecisionWhereErfcIsRepresentable) {
  // Reference: exp(x^2) erfc(x) in long double (64-bit mantissa on x86, 113 on aarch64), finite
  // up to x = 26 where erfc underflows in double. Measured worst relative difference 3.8e-16
  // over this grid (4.6e-16 on a 10x finer one), both sides of the x = 4 switch to the
  // continued fraction.
  double worst = 0.0;
  for (int i = 0; i <= 3100; ++i) {
    const double x = -5.0 + 0.01 * i;
    const long double xl = x;
    const long double reference = std::exp(xl * xl) * std::erfc(xl);
    const double relative = static_cast<double>(std::abs((erfcx(x) - reference) / reference));
    worst = std::max(worst, relative);
  }
  EXPECT_LT(worst, 1e-14);
}

TEST(Erfcx, ContinuesWhereErfcUnderflows) {
  // Asymptotic series erfcx(x) = 1/(x sqrt(pi)) (1 - 1/(2x^2) + 3/(4x^4) - 15/(8x^6) + ...)
  // [A&S 7.1.23]: at x = 100 the first dropped term is 7e-16 relative; measured 6.7e-16.
  for (double x : {100.0, 1e4, 1e8, 1e150, 1e300, 1.7e308}) {
    const double u = 1.0 / (x * x);
    const double asymptotic = (1.0 / std::sqrt(kPi)) / x * (1.0 - u * (0.5 - u * (0.75 - u * 1.875)));
    EXPECT_NEAR(erfcx(x) / asymptotic, 1.0, 2e-15) << "x = " << x;
  }
  EXPECT_EQ(erfcx(std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_DOUBLE_EQ(erfcx(0.0), 1.0);
  EXPECT_TRUE(std::isnan(erfcx(std::numeric_limits<double>::quiet_NaN())));
  // Negative arguments: 2 exp(x^2) - erfcx(-x), overflowing only where exp(x^2) does.
  EXPECT_NEAR(erfcx(-1.0) / (std::exp(1.0) * std::erfc(-1.0)), 1.0, 1e-15);
  EXPECT_TRUE(std::isinf(erfcx(-30.0)));
  EXPECT_GT(erfcx(-1e200), 0.0);
  EXPECT_TRUE(std::isinf(erfcx(-1e200)));
}

TEST(ErfDifference, KeepsRelativeAccuracyInTheTails) {
  // erf(11) - erf(10) = erfc(10) - erfc(11) = 2.088e-45 - 1.44e-54: the naive difference gives 0.
  EXPECT_NEAR(erf_difference(11.0, 10.0) / (std::erfc(10.0) - std::erfc(11.0)), 1.0, 1e-15);
  EXPECT_NEAR(erf_difference(-10.0, -11.0) / (std::erfc(10.0) - std::erfc(11.0)), 1.0, 1e-15);
  EXPECT_NEAR(erf_difference(1.0, -0.5), std::erf(1.0) - std::erf(-0.5), 1e-16);
  EXPECT_EQ(erf_difference(2.0, 2.0), 0.0);
}

TEST(GaussLegendre, SmallRulesAreTheTextbookOnes) {
  const auto one = gauss_legendre(1);
  ASSERT_EQ(one.nodes.size(), 1u);
  EXPECT_EQ(one.nodes[0], 0.0);
  EXPECT_DOUBLE_EQ(one.weights[0], 2.0);
  const auto two = gauss_legendre(2);
  EXPECT_DOUBLE_EQ(two.nodes[1], 1.0 / std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(two.nodes[0], -1.0 / std::sqrt(3.0));
  EXPECT_DOUBLE_EQ(two.weights[0], 1.0);
  const auto three = gauss_legendre(3);
  EXPECT_EQ(three.nodes[1], 0.0);
  EXPECT_DOUBLE_EQ(three.nodes[2], std::sqrt(0.6));
  EXPECT_DOUBLE_EQ(three.weights[1], 8.0 / 9.0);
  EXPECT_DOUBLE_EQ(three.weights[0], 5.0 / 9.0);
  EXPECT_THROW(gauss_legendre(0), std::invalid_argument);
}

TEST(GaussLegendre, IntegratesPolynomialsOfDegreeTwoNMinusOneExactly) {
  for (int n : {5, 32, 96, 200}) {
    const auto rule = gauss_legendre(n);
    for (std::size_t k = 1; k < rule.nodes.size(); ++k) ASSERT_LT(rule.nodes[k - 1], rule.nodes[k]);
    // Monomials x^m, m <= 2n - 1, integrate to 2/(m+1) for even m and 0 for odd m. Measured
    // worst error 1.3e-15 (n = 200).
    for (int m = 0; m <= 2 * n - 1; m += (m < 20 ? 1 : 17)) {
      double sum = 0.0;
      for (std::size_t k = 0; k < rule.nodes.size(); ++k) {
        sum += rule.weights[k] * std::pow(rule.nodes[k], m);
      }
      const double exact = m % 2 == 0 ? 2.0 / (m + 1) : 0.0;
      EXPECT_NEAR(sum, exact, 5e-15) << "n = " << n << ", m = " << m;
    }
    // A smooth non-polynomial: exp on [-1, 1] (the n = 5 rule is still 8e-10 off).
    if (n < 32) continue;
    double sum = 0.0;
    for (std::size_t k = 0; k < rule.nodes.size(); ++k) sum += rule.weights[k] * std::exp(rule.nodes[k]);
    EXPECT_NEAR(sum, std::exp(1.0) - std::exp(-1.0), 5e-15) << "n = " << n;
  }
}

}  // namespace
