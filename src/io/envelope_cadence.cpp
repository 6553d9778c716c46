// The envelopes' sampling cadence: signal travel per support since the last sample.
#include "sphflood/io/envelope_cadence.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "sphflood/core/types.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::io {

double fastest_signal_per_support(const ParticleFields& f) {
  double r = 0.0;
  const auto n = static_cast<std::ptrdiff_t>(f.x.size());
  // max is exact, so the reduction gives the same value for any thread count.
#pragma omp parallel for simd schedule(static) reduction(max : r) if (f.x.size() > swe::kParallelMin)
  for (std::ptrdiff_t j = 0; j < n; ++j) {
    const double d = std::max(f.rho[j] / kWaterDensity, 0.0);
    // sqrt, not hypot, and an OpenMP simd max: the loop vectorises.
    r = std::max(r, (std::sqrt(f.u[j] * f.u[j] + f.v[j] * f.v[j]) + std::sqrt(kGravity * d)) / f.h0[j]);
  }
  return r;
}

void EnvelopeCadence::add_event(double t) {
  events_.insert(std::upper_bound(events_.begin(), events_.end(), t), t);
}

bool EnvelopeCadence::due(const ParticleFields& f, double t, double dt, bool force) {
  accumulated_ += dt * fastest_signal_per_support(f);
  // An event in (t - dt, t]: the first one after t - dt is at most t.
  const auto next = std::upper_bound(events_.begin(), events_.end(), t - dt);
  const bool event = next != events_.end() && *next <= t;
  if (!force && !event && accumulated_ < travel_) return false;
  accumulated_ = 0.0;
  return true;
}

}  // namespace sphflood::io
