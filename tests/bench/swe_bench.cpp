// sphflood_bench: particle-steps per second of the SPH-SWE time loop on a 2-D dam break.
//
//   sphflood_bench [N=100000] [K=50]
//
// A square box with walls, 2 m of water in the left half and 1 m in the right half, flat
// frictionless bed (Lax-Friedrichs + MUSCL, Newton-Raphson every step): N fluid particles, K
// steps after start-up, timed for 1 and 2 OpenMP threads. Prints a table; not a ctest test,
// because shared machines make timings noisy: compare ratios and repeat.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using namespace sphflood;

struct Timing {
  std::size_t particles;
  long steps;
  double seconds;
};

Timing run(std::size_t n_target, long k, int threads) {
  omp_set_num_threads(threads);
  const int n = static_cast<int>(std::lround(std::sqrt(static_cast<double>(n_target))));
  const double dx = 1.0, s = kernels::lattice_sum<2>(1.2);
  particles::FluidParticles f;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const double d = a < n / 2 ? 2.0 : 1.0;
      f.add((a + 0.5) * dx, (b + 0.5) * dx, kWaterDensity * d * dx * dx / s, kWaterDensity * d, 1.2 * dx);
    }
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = config.walls.y_max = n * dx;
  config.calibrate_masses = false;
  integrate::Simulation sim(std::move(f), config);
  sim.advance(sim.last_dt());  // one step to reach steady-state allocations
  const long first = sim.steps();
  const auto start = std::chrono::steady_clock::now();
  while (sim.steps() < first + k) sim.advance(sim.time() + sim.last_dt());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {sim.fluid_count(), sim.steps() - first, seconds};
}

}  // namespace

int main(int argc, char** argv) {
  const std::size_t n = argc > 1 ? std::strtoul(argv[1], nullptr, 10) : 100000;
  const long k = argc > 2 ? std::strtol(argv[2], nullptr, 10) : 50;
  std::printf("%-8s %-10s %-6s %-10s %-16s\n", "threads", "particles", "steps", "wall_s", "particle-steps/s");
  double base = 0.0;
  for (int threads : {1, 2}) {
    const Timing t = run(n, k, threads);
    const double rate = static_cast<double>(t.particles) * static_cast<double>(t.steps) / t.seconds;
    if (threads == 1) base = rate;
    std::printf("%-8d %-10zu %-6ld %-10.3f %-16.3e (x%.2f)\n", threads, t.particles, t.steps, t.seconds, rate, rate / base);
  }
  return 0;
}
