// E1, E2, Einf relative error norms and linear interpolation of reference profiles.
#include "sphflood/verify/error_norms.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sphflood::verify {

namespace {

// numerator / denominator, with the 0/0 = 0 and x/0 = inf convention documented in the header.
double ratio(double numerator, double denominator) {
  if (std::isnan(numerator) || std::isnan(denominator)) return std::numeric_limits<double>::quiet_NaN();
  if (denominator > 0.0) return numerator / denominator;
  return numerator > 0.0 ? std::numeric_limits<double>::infinity() : 0.0;
}

void check_profile(std::span<const double> xs, std::span<const double> values) {
  if (xs.empty() || xs.size() != values.size()) {
    throw std::invalid_argument("interpolate_linear: need a non-empty profile with as many values (" +
                                std::to_string(values.size()) + ") as positions (" +
                                std::to_string(xs.size()) + ")");
  }
  for (std::size_t i = 1; i < xs.size(); ++i) {
    if (!(xs[i] > xs[i - 1])) {
      throw std::invalid_argument("interpolate_linear: positions must increase strictly (x[" +
                                  std::to_string(i) + "] = " + std::to_string(xs[i]) + ")");
    }
  }
}

double interpolate_checked(std::span<const double> xs, std::span<const double> values, double point) {
  if (std::isnan(point)) return point;
  if (point <= xs.front()) return values.front();
  if (point >= xs.back()) return values.back();
  // First node strictly right of the point; point > xs.front() guarantees upper > begin.
  const auto upper = std::upper_bound(xs.begin(), xs.end(), point);
  const auto i = static_cast<std::size_t>(upper - xs.begin());
  const double fraction = (point - xs[i - 1]) / (xs[i] - xs[i - 1]);
  return values[i - 1] + fraction * (values[i] - values[i - 1]);
}

}  // namespace

ErrorNorms error_norms(std::span<const double> numerical, std::span<const double> exact,
                       std::span<const std::uint8_t> mask) {
  if (numerical.size() != exact.size() || (!mask.empty() && mask.size() != exact.size())) {
    throw std::invalid_argument("error_norms: sizes differ (numerical " +
                                std::to_string(numerical.size()) + ", exact " +
                                std::to_string(exact.size()) + ", mask " +
                                std::to_string(mask.size()) + ")");
  }
  double sum_abs_error = 0.0, sum_abs_exact = 0.0, sum_sq_error = 0.0, sum_sq_exact = 0.0;
  double max_error = 0.0, max_exact = 0.0;
  bool any_nan = false;
  ErrorNorms norms;
  for (std::size_t i = 0; i < exact.size(); ++i) {
    if (!mask.empty() && mask[i] == 0) continue;
    const double error = std::abs(numerical[i] - exact[i]);
    const double size = std::abs(exact[i]);
    // std::max would silently drop a NaN, so it is tracked explicitly.
    any_nan = any_nan || std::isnan(error) || std::isnan(size);
    sum_abs_error += error;
    sum_abs_exact += size;
    sum_sq_error += error * error;
    sum_sq_exact += size * size;
    max_error = std::max(max_error, error);
    max_exact = std::max(max_exact, size);
    ++norms.count;
  }
  // No samples (an empty mask, say) must not read as a perfect match.
  if (any_nan || norms.count == 0) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    norms.e1 = norms.e2 = norms.einf = norms.max_abs = nan;
    return norms;
  }
  norms.e1 = ratio(sum_abs_error, sum_abs_exact);
  norms.e2 = std::sqrt(ratio(sum_sq_error, sum_sq_exact));
  norms.einf = ratio(max_error, max_exact);
  norms.max_abs = max_error;
  return norms;
}

std::vector<std::uint8_t> mask_above(std::span<const double> values, double threshold) {
  std::vector<std::uint8_t> mask(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) mask[i] = values[i] > threshold ? 1 : 0;
  return mask;
}

double interpolate_linear(std::span<const double> xs, std::span<const double> values, double point) {
  check_profile(xs, values);
  return interpolate_checked(xs, values, point);
}

std::vector<double> interpolate_linear(std::span<const double> xs, std::span<const double> values,
                                       std::span<const double> points) {
  check_profile(xs, values);
  std::vector<double> result(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) result[i] = interpolate_checked(xs, values, points[i]);
  return result;
}

}  // namespace sphflood::verify
