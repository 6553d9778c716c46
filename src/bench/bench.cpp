// Benchmark scenes (the synthetic dam break), resident memory, and the timed step loop.
#include "sphflood/bench/bench.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/scene/solver_settings.hpp"

namespace sphflood::bench {

Transport transport_from_name(const std::string& name) {
  if (name == "none") return Transport::kNone;
  if (name == "isotropic") return Transport::kIsotropic;
  if (name == "elder") return Transport::kElder;
  throw InputError("--transport must be none, isotropic or elder (got \"" + name + "\")");
}

std::string to_string(Transport t) {
  switch (t) {
    case Transport::kNone: return "none";
    case Transport::kIsotropic: return "isotropic";
    case Transport::kElder: return "elder";
  }
  return "";
}

DamBreak make_dam_break(const DamBreakOptions& o) {
  if (o.particles < 4)
    throw InputError("--particles " + std::to_string(o.particles) + ": at least 4 fluid particles are needed");
  if (o.particles > (std::size_t{1} << 25))
    throw InputError("--particles " + std::to_string(o.particles) + ": at most 2^25 fluid particles");
  if (!(o.spacing > 0.0) || !(o.depth > 0.0) || !(o.manning >= 0.0) || !(o.diffusivity >= 0.0))
    throw InputError("dam break: spacing and depth must be positive, Manning n and D not negative");
  const int n = static_cast<int>(std::lround(std::sqrt(static_cast<double>(o.particles))));
  const double dx = o.spacing, kappa = 1.2;
  const double mass = kWaterDensity * o.depth * dx * dx / kernels::lattice_sum<2>(kappa);
  DamBreak d;
  auto& f = d.particles;
  const std::size_t count = static_cast<std::size_t>(n) * static_cast<std::size_t>(n);
  for (auto& [name, a] : f.named_arrays()) a->reserve(count);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const double x = (a + 0.5) * dx, y = (b + 0.5) * dx;
      // The half next to the dam at x = n dx, or a ramp up to it.
      const double c = o.ramp ? x / (n * dx) : x > 0.5 * n * dx ? 1.0 : 0.0;
      f.add(x, y, mass, kWaterDensity * o.depth, kappa * dx, c);
    }

  scene::Scene sc;  // the defaults of `sphflood run`
  switch (o.transport) {
    case Transport::kNone: sc.set("transport.model", "none", "bench"); break;
    case Transport::kIsotropic:
      sc.set("transport.model", "constant", "bench");
      sc.set("transport.diffusivity", std::to_string(o.diffusivity), "bench");
      break;
    case Transport::kElder: sc.set("transport.model", "elder", "bench"); break;
  }
  d.config = scene::simulation_config(sc, 2);
  d.config.walls.x_min = d.config.walls.y_min = 0.0;
  d.config.walls.x_max = 2.0 * n * dx;
  d.config.walls.y_max = n * dx;
  d.config.manning = o.manning;
  return d;
}

std::size_t resident_bytes() {
  std::ifstream statm("/proc/self/statm");
  std::size_t pages = 0, resident = 0;
  if (!(statm >> pages >> resident)) return 0;
  return resident * static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
}

std::size_t peak_resident_bytes() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0;
  return static_cast<std::size_t>(u.ru_maxrss) * 1024;  // Linux reports kilobytes
}

double process_cpu_seconds() {
  rusage u{};
  if (getrusage(RUSAGE_SELF, &u) != 0) return 0.0;
  const auto seconds = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return seconds(u.ru_utime) + seconds(u.ru_stime);
}

namespace {

// Times `step` until `more` says stop, with the phase timers reset first; the particle-steps
// count the fluid particles each step starts with, as `sphflood run` counts them.
template <class Step, class More>
StepTiming time_loop(integrate::Simulation& sim, Step step, More more) {
  sim.reset_phase_times();
  const integrate::TransportTotals before = sim.transport_totals();
  StepTiming t;
  double particle_steps = 0.0;
  const double cpu_start = process_cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  long steps = 0;
  while (more(steps)) {
    particle_steps += static_cast<double>(sim.fluid_count());
    step();
    ++steps;
  }
  t.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  t.cpu_s = process_cpu_seconds() - cpu_start;
  t.particle_steps_per_cpu_s = t.cpu_s > 0.0 ? particle_steps / t.cpu_s : 0.0;
  double load[1] = {0.0};
  if (getloadavg(load, 1) == 1) t.load_average = load[0];
  t.steps = steps;
  t.particles = sim.fluid_count();
  t.particle_steps_per_s = t.wall_s > 0.0 ? particle_steps / t.wall_s : 0.0;
  const integrate::TransportTotals& after = sim.transport_totals();
  if (after.limiter_rows > before.limiter_rows)
    t.quiet_share = static_cast<double>(after.quiet_rows - before.quiet_rows) /
                    static_cast<double>(after.limiter_rows - before.limiter_rows);
  if (t.wall_s > 0.0) {
    const integrate::PhaseTimes p = sim.phase_times();
    t.shares = {p.neighbours / t.wall_s, p.density / t.wall_s, p.forces / t.wall_s, p.transport / t.wall_s,
                p.bookkeeping / t.wall_s};
  }
  return t;
}

}  // namespace

StepTiming time_steps(integrate::Simulation& sim, long warmup, long steps) {
  // Each step is asked to end well beyond its own length, so it is never shortened (an open
  // boundary's hydrograph is checked only that far ahead).
  const auto step = [&sim] { sim.advance_step(sim.time() + 10.0 * sim.last_dt()); };
  for (long k = 0; k < warmup; ++k) step();
  return time_loop(sim, step, [steps](long done) { return done < steps; });
}

StepTiming time_run_steps(integrate::Simulation& sim, double duration, double every) {
  // The forecast's loop without its observers and outputs: each step ends at the next output
  // time at the latest, as `sphflood run` steps.
  long next_output = 1;
  const auto step = [&] {
    const double t_out = std::min(duration, static_cast<double>(next_output) * every);
    sim.advance_step(t_out);
    if (sim.time() >= t_out) ++next_output;
  };
  return time_loop(sim, step, [&](long) { return sim.time() < duration; });
}

}  // namespace sphflood::bench
