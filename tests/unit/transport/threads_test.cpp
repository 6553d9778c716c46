// Pollutant diffusion gives bit-identical concentrations with 1 and 2 OpenMP threads.
#include <gtest/gtest.h>
#include <omp.h>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using namespace sphflood;

// A dam break of 70 x 70 particles (above swe::kParallelMin) with a concentration step across
// the dam, so that the Elder tensor is anisotropic where the water moves.
std::vector<double> run(int threads, const transport::DiffusivityParameters& d) {
  omp_set_num_threads(threads);
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<2>(1.2);
  for (int a = 0; a < 70; ++a)
    for (int b = 0; b < 70; ++b) {
      const double x = a + 0.5, y = b + 0.5;
      const double depth = x < 35.0 ? 2.0 : 1.0;
      f.add(x, y, kWaterDensity * depth / s, kWaterDensity * depth, 1.2, y < 30.0 ? 1.0 : 0.0);
    }
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = config.walls.y_max = 70.0;
  config.manning = 0.03;
  config.reorder_every = 5;
  config.diffusivity = d;
  integrate::Simulation sim(std::move(f), config);
  sim.advance(1.5);
  EXPECT_GT(sim.transport_totals().calls, 0);
  const auto& c = sim.particles().conc;
  return {c.begin(), c.begin() + static_cast<std::ptrdiff_t>(sim.fluid_count())};
}

void expect_identical(const transport::DiffusivityParameters& d) {
  const std::vector<double> a = run(1, d), b = run(2, d);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << i;
}

TEST(TransportThreads, IsotropicDiffusionIsIdenticalForOneAndTwoThreads) {
  expect_identical(transport::DiffusivityParameters::isotropic_constant(2.0));
}

TEST(TransportThreads, ElderTensorDiffusionIsIdenticalForOneAndTwoThreads) {
  transport::DiffusivityParameters d;
  d.model = transport::DiffusivityModel::kElder;
  d.background = 0.01;
  expect_identical(d);
}

}  // namespace
