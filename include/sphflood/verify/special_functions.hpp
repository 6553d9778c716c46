// Special functions the exact solutions need: overflow-free erfcx, tail-accurate erf differences, Gauss-Legendre rules.
#pragma once

#include <vector>

namespace sphflood::verify {

// Scaled complementary error function erfcx(x) = exp(x^2) erfc(x) [Abramowitz & Stegun 7.1.2].
// Finite and accurate (about 1e-15 relative) for every x where the value is representable: for
// large x, erfc(x) underflows (x > 26.5) long before erfcx(x) ~ 1/(x sqrt(pi)) does. Uses
// exp(x^2) erfc(x) with x^2 split exactly for 0 <= x < 4, the Laplace continued fraction
//   erfcx(x) = (1/sqrt(pi)) / (x + (1/2)/(x + 1/(x + (3/2)/(x + ...))))   [A&S 7.1.14]
// for x >= 4, and erfcx(x) = 2 exp(x^2) - erfcx(-x) for x < 0 (overflows to +inf below -26.6).
double erfcx(double x);

// erf(a) - erf(b) without the cancellation of the naive difference when a and b lie in the same
// tail: erfc(b) - erfc(a) when both are positive, erfc(-a) - erfc(-b) when both are negative.
// This keeps the far field of the box and disc solutions relatively accurate (down to ~1e-300).
double erf_difference(double a, double b);

// n-point Gauss-Legendre rule on [-1, 1]: integral f ~ sum_k weights[k] f(nodes[k]), exact for
// polynomials of degree 2n - 1 [Abramowitz & Stegun 25.4.29]. Nodes ascending.
struct GaussLegendreRule {
  std::vector<double> nodes;
  std::vector<double> weights;
};

// Computes the rule by Newton iteration on the Legendre polynomial P_n (three-term recurrence
// (k+1) P_{k+1} = (2k+1) x P_k - k P_{k-1}, P_n' = n (x P_n - P_{n-1}) / (x^2 - 1)), starting from
// the asymptotic guess cos(pi (k + 3/4) / (n + 1/2)); weights w_k = 2 / ((1 - x_k^2) P_n'(x_k)^2).
// Nodes and weights are accurate to a few ulp. Throws std::invalid_argument for n < 1.
GaussLegendreRule gauss_legendre(int n);

}  // namespace sphflood::verify
