// The per-step stability watch: time-step collapse, broken quantities, water above the head bound.
#include "sphflood/integrate/stability_watch.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::integrate {

namespace {
const std::string kPrefix = "simulation/stability/";
}

void StabilityWatch::start(const particles::FluidParticles& f, std::size_t n, bool closed) {
  bound_ = {};
  if (!closed || n == 0) return;
  double head = -std::numeric_limits<double>::infinity(), deepest = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double v2 = f.u_full[i] * f.u_full[i] + f.v_full[i] * f.v_full[i];
    head = std::max(head, f.bed[i] + f.depth[i] + 0.5 * v2 / kGravity);
    deepest = std::max(deepest, f.depth[i]);
  }
  bound_.head = head;
  bound_.slack = 0.25 * deepest;
}

void StabilityWatch::time_step_collapsed(double dt, double dt_initial, const particles::FluidParticles& f,
                                         std::size_t i, StepPlace at) const {
  const double speed = std::hypot(f.u_full[i], f.v_full[i]);
  std::ostringstream m;
  m << "time step collapsed to " << dt << " s at t = " << at.t << " s, step " << at.steps << " (initial " << dt_initial
    << " s): the flow is unstable or a particle is isolated at a front; the step is set by particle " << i
    << " at local (" << f.x[i] << ", " << f.y[i] << ") m with speed " << speed << " m/s, depth " << f.depth[i]
    << " m, h " << f.h[i] << " m (h0 " << f.h0[i] << " m); term: the CFL limit h / (|v| + sqrt(g d)), "
    << (speed > std::sqrt(kGravity * std::max(f.depth[i], 0.0))
            ? "dominated by the flow speed |v| (the acceleration blew up)"
            : (f.h[i] < 0.5 * f.h0[i] ? "dominated by a collapsed smoothing length h"
                                       : "dominated by the wave celerity sqrt(g d) (a depth spike)"));
  throw NumericalError(m.str());
}

void StabilityWatch::check_state(const particles::FluidParticles& f, std::size_t n, StepPlace at) const {
  // The term: the first quantity of the step's chain (density/h solve -> accelerations ->
  // kick -> drift) that is broken.
  const auto broken = [&f](std::size_t i) -> const char* {
    if (!(f.depth[i] > 0.0) || !std::isfinite(f.depth[i])) return "depth (term: the density/h solve)";
    if (!std::isfinite(f.ax[i]) || !std::isfinite(f.ay[i])) return "acceleration (term: the pressure, stabilisation and bed forces)";
    if (!std::isfinite(f.u[i]) || !std::isfinite(f.v[i])) return "velocity (term: the kick with friction)";
    if (!std::isfinite(f.x[i]) || !std::isfinite(f.y[i])) return "position (term: the drift)";
    return nullptr;
  };
  // The first broken particle by index (a min reduction: the same one for any thread count).
  std::size_t first = n;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static) reduction(min : first)
  for (std::size_t i = 0; i < n; ++i)
    if (broken(i)) first = std::min(first, i);
  if (first == n) return;
  const std::size_t i = first;
  std::ostringstream m;
  m << "non-finite or negative " << broken(i) << " of particle " << i << " at (" << f.x[i] << ", " << f.y[i]
    << ") m, t = " << at.t << " s, step " << at.steps << " (depth " << f.depth[i] << " m, h " << f.h[i] << " m)";
  throw NumericalError(m.str());
}

// The physical bound of a closed domain (or one open only through free outflows): friction,
// bores and outflow only take energy away, so no water surface rises above the initial largest
// energy head H0. A particle's surface b + d carries the summation depth, smoothed over its
// support: on a bank it may stand up to the bed relief of that support, 2 max(h, h0) |grad b|,
// above the water's true level. Piling is water, not one particle: the run fails when more than
// 1 % of the water mass stands more than the allowance (25 % of the deepest initial water) above
// H0 plus relief, or any particle more than twice the allowance (measurements: docs/decisions.md).
void StabilityWatch::check_head(const particles::FluidParticles& f, std::size_t n, StepPlace at, bool refining) {
  if (!std::isfinite(bound_.head)) return;
  const auto excess = [&](std::size_t i) {
    const double relief = 2.0 * std::max(f.h[i], f.h0[i]) * std::hypot(f.bed_dx[i], f.bed_dy[i]);
    return f.bed[i] + f.depth[i] - (bound_.head + relief);
  };
  std::size_t first_far = n, first_over = n;  // the first beyond two allowances, and beyond one
  double largest = excess_, mass_over = 0.0, mass = 0.0;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static) \
    reduction(min : first_far, first_over) reduction(max : largest) reduction(+ : mass_over, mass)
  for (std::size_t i = 0; i < n; ++i) {
    const double e = excess(i);
    largest = std::max(largest, e);
    mass += f.mass[i];
    if (e > bound_.slack) {
      mass_over += f.mass[i];
      first_over = std::min(first_over, i);
    }
    if (e > 2.0 * bound_.slack) first_far = std::min(first_far, i);
  }
  excess_ = largest;
  std::size_t i = n;
  if (first_far < n) i = first_far;
  else if (mass_over > 0.01 * mass) i = first_over;
  if (i == n) return;
  std::ostringstream m;
  m << "the water surface of particle " << i << " at (" << f.x[i] << ", " << f.y[i] << ") m stands at "
    << f.bed[i] + f.depth[i] << " m, " << excess(i) << " m above the initial largest energy head " << bound_.head
    << " m and the bed relief of its support, with " << 100.0 * mass_over / mass << " % of the water more than "
    << bound_.slack << " m above it, at t = " << at.t << " s, step " << at.steps << " (depth " << f.depth[i] << " m, h "
    << f.h[i] << " m; term: the energy-head bound of a domain without inflow): no flow can raise water there, so the "
       "solution has failed (water piled up by the pressure form, clumped particles or too long a step; try "
       "swe.pressure = \"blended\", a smaller time.cfl or a finer spacing"
    << (refining ? ", or refine.enabled = false: split particles can pile up in deep fast water)" : ")");
  throw NumericalError(m.str());
}

void StabilityWatch::save(StateRecord& r) const {
  if (!std::isfinite(bound_.head)) return;
  r.scalars[kPrefix + "head"] = bound_.head;
  r.scalars[kPrefix + "slack"] = bound_.slack;
  r.scalars[kPrefix + "head_excess"] = excess_;
}

// A checkpoint without the bound (an open or periodic domain) leaves it off.
void StabilityWatch::restore(const StateRecord& r) {
  if (!r.scalars.contains(kPrefix + "head")) return;
  bound_ = {r.scalar(kPrefix + "head"), r.scalar(kPrefix + "slack")};
  excess_ = r.scalar(kPrefix + "head_excess");
}

}  // namespace sphflood::integrate
