// The decimals of the output time tag, and the tag itself.
#include "sphflood/io/time_tag.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace sphflood::io {
namespace {

constexpr int kDecimalChoices[] = {0, 3, 6, 9};

// Whether x is a whole multiple of 10^-decimals, to a millionth of that step (k * every in
// floating point is off by a few ulps: 3 * 0.1 = 0.30000000000000004).
bool is_multiple_of_step(double x, int decimals) {
  const double scaled = x * std::pow(10.0, decimals);
  return std::abs(scaled - std::round(scaled)) <= 1e-6 * std::max(1.0, std::abs(scaled) * 1e-9);
}

// The shortest gap between two output times: the interval, or the last one before the
// duration when the duration is no multiple of it.
double shortest_gap(double every, double duration) {
  const double last_regular = std::floor(duration / every * (1.0 + 1e-12)) * every;
  const double tail = duration - last_regular;
  return tail > 1e-12 * duration ? std::min(every, tail) : every;
}

}  // namespace

TimeTag::TimeTag(double every, double duration) {
  if (!(every > 0.0) || !(duration > 0.0)) return;  // a single output at t = 0
  for (int d : kDecimalChoices)
    if (is_multiple_of_step(every, d) && is_multiple_of_step(duration, d)) {
      decimals_ = d;
      return;
    }
  const double gap = shortest_gap(every, duration);
  decimals_ = 9;
  for (int d : kDecimalChoices)
    if (d > 0 && std::pow(10.0, -d) <= 0.01 * gap) {
      decimals_ = d;
      return;
    }
}

std::string TimeTag::operator()(double t) const {
  char buffer[48];
  if (decimals_ == 0)
    std::snprintf(buffer, sizeof buffer, "t%06lld", static_cast<long long>(std::llround(t)));
  else  // six integer digits, the point and the decimals: width 7 + decimals
    std::snprintf(buffer, sizeof buffer, "t%0*.*f", 7 + decimals_, decimals_, t);
  return buffer;
}

}  // namespace sphflood::io
