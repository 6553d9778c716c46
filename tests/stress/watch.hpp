// The stability watch of the stress suite: advances a Simulation one step at a time and asserts,
// after every step, the issue-8 invariants (finite fields, depth > 0, 0 <= C <= max initial C,
// water and pollutant mass closed, no collapse of the time step), recording the extremes.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>

#include "sphflood/core/error.hpp"
#include "sphflood/integrate/simulation.hpp"

namespace sphflood::stress {

struct Extremes {
  double min_depth = std::numeric_limits<double>::infinity();
  double max_depth = 0.0;
  double dt0 = 0.0;               // first step's dt
  double min_dt_ratio = std::numeric_limits<double>::infinity();  // min dt / dt0
  double max_water_error = 0.0;   // |m + removed - m0| / m0
  double max_pollutant_error = 0.0;  // |pollutant_balance().relative_residual()|
  double c_min = std::numeric_limits<double>::infinity(), c_max = -std::numeric_limits<double>::infinity();
  double max_speed = 0.0;
  long steps = 0;
  std::size_t particles = 0, removed = 0;
  double wall_s = 0.0;
  std::string failure;  // the NumericalError text if the solver stopped
};

struct WatchOptions {
  double tolerance = 1e-10;      // relative, water and pollutant
  bool allow_removals = false;   // closed scenes: no particle may leave
  // Extra per-step check (e.g. no particle on a nodata cell); returns "" when fine.
  std::function<std::string(const integrate::Simulation&)> extra;
};

inline bool finite_row(const particles::FluidParticles& p, std::size_t i) {
  for (double v : {p.x[i], p.y[i], p.u[i], p.v[i], p.u_full[i], p.v_full[i], p.ax[i], p.ay[i], p.mass[i], p.rho[i],
                   p.h[i], p.omega[i], p.depth[i], p.psi[i], p.bed[i], p.bed_dx[i], p.bed_dy[i], p.conc[i]})
    if (!std::isfinite(v)) return false;
  return true;
}

// Runs to t_end with every invariant asserted after every step (gtest fatal failures inside;
// call through ASSERT_NO_FATAL_FAILURE). `c_max0` is the largest initial C.
inline void advance_watched(integrate::Simulation& sim, double t_end, Extremes& e, const WatchOptions& o = {}) {
  const auto start = std::chrono::steady_clock::now();
  const double m0 = sim.water_mass();
  const auto& p0 = sim.particles();
  double c_max0 = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) c_max0 = std::max(c_max0, p0.conc[i]);
  const double c_bound = c_max0;
  while (sim.time() < t_end) {
    const double t_before = sim.time();
    try {
      sim.advance_step(t_end);
    } catch (const NumericalError& err) {
      e.failure = err.what();
      e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      FAIL() << "solver stopped after t = " << t_before << " s (step " << sim.steps() << "): " << err.what();
    }
    ++e.steps;
    const double dt = sim.last_dt();
    if (e.steps == 1) e.dt0 = dt;
    // The step that lands on t_end is shortened on purpose (to >= half a CFL step).
    if (sim.time() < t_end) e.min_dt_ratio = std::min(e.min_dt_ratio, dt / e.dt0);
    ASSERT_GE(dt, 1e-4 * e.dt0) << "time step collapsed at t = " << sim.time();
    const auto& p = sim.particles();
    const std::size_t n = sim.fluid_count();
    ASSERT_GT(n, 0u) << "t = " << sim.time();
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_TRUE(finite_row(p, i)) << "non-finite field on particle " << i << " at (" << p.x[i] << ", " << p.y[i]
                                    << "), t = " << sim.time();
      ASSERT_GT(p.depth[i], 0.0) << "particle " << i << " at (" << p.x[i] << ", " << p.y[i] << "), t = " << sim.time();
      ASSERT_GE(p.conc[i], 0.0) << "particle " << i << ", t = " << sim.time();
      ASSERT_LE(p.conc[i], c_bound) << "particle " << i << ", t = " << sim.time();
      e.min_depth = std::min(e.min_depth, p.depth[i]);
      e.max_depth = std::max(e.max_depth, p.depth[i]);
      e.c_min = std::min(e.c_min, p.conc[i]);
      e.c_max = std::max(e.c_max, p.conc[i]);
      e.max_speed = std::max(e.max_speed, std::hypot(p.u_full[i], p.v_full[i]));
    }
    const double water_error = std::abs(sim.water_mass() + sim.removals().mass - m0) / m0;
    e.max_water_error = std::max(e.max_water_error, water_error);
    ASSERT_LE(water_error, o.tolerance) << "water mass at t = " << sim.time();
    if (!o.allow_removals) {
      ASSERT_EQ(sim.removals().count(), 0u) << "particles left a closed scene by t = " << sim.time();
    }
    const double pollutant_error = std::abs(sim.pollutant_balance().relative_residual());
    if (c_max0 > 0.0) {
      e.max_pollutant_error = std::max(e.max_pollutant_error, pollutant_error);
      ASSERT_LE(pollutant_error, o.tolerance) << "pollutant balance at t = " << sim.time();
    }
    if (o.extra) {
      const std::string problem = o.extra(sim);
      ASSERT_TRUE(problem.empty()) << problem << " (t = " << sim.time() << ")";
    }
  }
  e.particles = sim.fluid_count();
  e.removed = sim.removals().count();
  e.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

inline void print(const std::string& scene, const Extremes& e) {
  std::printf("stress %s: %zu particles, %ld steps, min depth %.3e m, max depth %.3f m, max speed %.3f m/s, "
              "min dt/dt0 %.3e (dt0 %.3e s), water error %.1e, pollutant residual %.1e, C [%.6g, %.6g], removed %zu, %.1f s\n",
              scene.c_str(), e.particles, e.steps, e.min_depth, e.max_depth, e.max_speed, e.min_dt_ratio, e.dt0,
              e.max_water_error, e.max_pollutant_error, e.c_min, e.c_max, e.removed, e.wall_s);
  std::fflush(stdout);
}

}  // namespace sphflood::stress
