// The time loop gives bit-identical results with 1 and 2 OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using namespace sphflood;

particles::FluidParticles square_dam(int n, double dx) {
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<2>(1.2);
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const double x = (a + 0.5) * dx, y = (b + 0.5) * dx;
      const double d = (x < 0.5 * n * dx) ? 2.0 : 1.0;
      f.add(x, y, kWaterDensity * d * dx * dx / s, kWaterDensity * d, 1.2 * dx);
    }
  return f;
}

particles::FluidParticles run(int threads) {
  omp_set_num_threads(threads);
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = config.walls.y_max = 70.0;
  config.reorder_every = 5;  // exercise the reordering as well
  integrate::Simulation sim(square_dam(70, 1.0), config);  // 4900 particles: above kParallelMin
  sim.advance(2.0);
  particles::FluidParticles f = sim.particles();
  f.resize(sim.fluid_count());
  return f;
}

TEST(Threads, OneAndTwoThreadsGiveIdenticalResults) {
  const particles::FluidParticles a = run(1);
  const particles::FluidParticles b = run(2);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a.x[i], b.x[i]) << i;
    ASSERT_EQ(a.y[i], b.y[i]) << i;
    ASSERT_EQ(a.u[i], b.u[i]) << i;
    ASSERT_EQ(a.rho[i], b.rho[i]) << i;
  }
  // The run did move the water (the dam broke), so the comparison is not between two
  // copies of the initial state.
  double max_u = 0.0;
  for (double u : a.u) max_u = std::max(max_u, std::abs(u));
  EXPECT_GT(max_u, 0.5);
}

}  // namespace
