// Relative error norms between a numerical and an exact field, and linear profile interpolation to pair them up.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace sphflood::verify {

// Relative norms over the paired samples i (those with mask[i] != 0 when a mask is given); e1 is
// the relative L1 error that ANUGA's analytical validation tests assert (docs/style.md):
//   e1   = sum |num_i - ex_i| / sum |ex_i|
//   e2   = sqrt(sum (num_i - ex_i)^2 / sum ex_i^2)
//   einf = max |num_i - ex_i| / max |ex_i|
// plus the absolute max_abs = max |num_i - ex_i| for fields whose exact value is zero (the velocity
// of a lake at rest), where the relative norms are 0 if the error is 0 too and +inf otherwise.
// A NaN anywhere in the used samples, or no sample at all, makes every norm NaN, so neither a
// diverged run nor an empty comparison passes a test of the form EXPECT_LT(e1, tolerance).
struct ErrorNorms {
  double e1 = 0.0;
  double e2 = 0.0;
  double einf = 0.0;
  double max_abs = 0.0;
  std::size_t count = 0;  // samples used
};

// Throws std::invalid_argument when the sizes differ (mask: empty or the same size).
ErrorNorms error_norms(std::span<const double> numerical, std::span<const double> exact,
                       std::span<const std::uint8_t> mask = {});

// mask[i] = 1 where values[i] > threshold: e.g. the wet nodes, h > 1e-3 m.
std::vector<std::uint8_t> mask_above(std::span<const double> values, double threshold);

// Piecewise-linear interpolation of the profile (xs, values) at `point`; xs strictly increasing.
// Outside [xs.front(), xs.back()] the end value is held (no extrapolation). Throws
// std::invalid_argument for an empty profile, mismatched sizes or xs not strictly increasing.
double interpolate_linear(std::span<const double> xs, std::span<const double> values, double point);

// The same at every point (the profile is checked once).
std::vector<double> interpolate_linear(std::span<const double> xs, std::span<const double> values,
                                       std::span<const double> points);

}  // namespace sphflood::verify
