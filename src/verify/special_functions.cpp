// erfcx, tail-accurate erf differences and Gauss-Legendre rules for the exact solutions.
#include "sphflood/verify/special_functions.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sphflood/core/types.hpp"

namespace sphflood::verify {

namespace {

// exp(x^2) with x^2 split into hi + lo exactly (fma), so the rounding of x^2 does not cost
// x^2 * eps of relative accuracy (1e-14 at x = 10) in the exponential.
double exp_of_square(double x) {
  const double hi = x * x;
  // Past exp's overflow threshold; also keeps fma(x, x, -inf) = -inf out of the product.
  if (hi > 710.0) return std::numeric_limits<double>::infinity();
  const double lo = std::fma(x, x, -hi);
  return std::exp(hi) * (1.0 + lo);
}

// Below this the direct form is accurate (erfc itself is accurate to ~1 ulp); above it the
// continued fraction converges to 1e-16 within kContinuedFractionTerms terms (measured: 20 terms
// give 3.5e-16 at x = 4, 1.6e-17 at x = 5).
constexpr double kContinuedFractionFrom = 4.0;
constexpr int kContinuedFractionTerms = 28;

double erfcx_nonnegative(double x) {
  if (x < kContinuedFractionFrom) return exp_of_square(x) * std::erfc(x);
  if (std::isinf(x)) return 0.0;
  // Backward evaluation of the continued fraction: stable, and no x^2 is formed, so it works
  // up to the largest doubles.
  double tail = x;
  for (int k = kContinuedFractionTerms; k >= 1; --k) tail = x + 0.5 * k / tail;
  // Divide last: sqrt(pi) * tail would overflow for x near the largest double.
  return (1.0 / std::sqrt(kPi)) / tail;
}

}  // namespace

double erfcx(double x) {
  if (std::isnan(x)) return x;
  if (x >= 0.0) return erfcx_nonnegative(x);
  // erfc(x) = 2 - erfc(-x); there is no cancellation here since erfcx(-x) <= 1 < 2 exp(x^2).
  return 2.0 * exp_of_square(x) - erfcx_nonnegative(-x);
}

double erf_difference(double a, double b) {
  if (a >= 0.0 && b >= 0.0) return std::erfc(b) - std::erfc(a);
  if (a <= 0.0 && b <= 0.0) return std::erfc(-a) - std::erfc(-b);
  return std::erf(a) - std::erf(b);
}

GaussLegendreRule gauss_legendre(int n) {
  if (n < 1) throw std::invalid_argument("gauss_legendre: n must be >= 1, got " + std::to_string(n));
  GaussLegendreRule rule;
  rule.nodes.assign(static_cast<std::size_t>(n), 0.0);
  rule.weights.assign(static_cast<std::size_t>(n), 0.0);

  // P_n(x) and P_n'(x) by the three-term recurrence (stable for |x| <= 1).
  const auto legendre = [n](double x, double& derivative) {
    double p_previous = 1.0;
    double p = x;
    for (int k = 1; k < n; ++k) {
      const double p_next = ((2.0 * k + 1.0) * x * p - k * p_previous) / (k + 1.0);
      p_previous = p;
      p = p_next;
    }
    derivative = n * (x * p - p_previous) / (x * x - 1.0);
    return p;
  };

  // The roots are symmetric; compute the positive half (and 0 for odd n).
  const int half = (n + 1) / 2;
  for (int k = 0; k < half; ++k) {
    double x = std::cos(kPi * (k + 0.75) / (n + 0.5));
    double derivative = 0.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      const double p = legendre(x, derivative);
      const double step = p / derivative;
      x -= step;
      // Newton converges quadratically from this guess, so once a step is below 1e-15 the
      // remaining error is far below an ulp of the node (|x| <= 1).
      if (std::abs(step) <= 1e-15) break;
    }
    legendre(x, derivative);
    const double weight = 2.0 / ((1.0 - x * x) * derivative * derivative);
    const auto low = static_cast<std::size_t>(k);
    const auto high = static_cast<std::size_t>(n - 1 - k);
    rule.nodes[low] = -x;
    rule.nodes[high] = x;
    rule.weights[low] = weight;
    rule.weights[high] = weight;
  }
  if (n % 2 == 1) rule.nodes[static_cast<std::size_t>(n / 2)] = 0.0;  // exactly, not ~1e-17
  return rule;
}

}  // namespace sphflood::verify
