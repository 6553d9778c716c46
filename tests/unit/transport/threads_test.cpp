// Pollutant diffusion gives bit-identical concentrations with 1 and 2 OpenMP threads, for one
// pollutant and for several species with decay; a species that starts as a copy of the first
// stays one bit for bit (one set of pair weights, applied to each species).
#include <gtest/gtest.h>
#include <omp.h>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using namespace sphflood;

// A dam break of 70 x 70 particles (above swe::kParallelMin) with a concentration step across
// the dam, so that the Elder tensor is anisotropic where the water moves.
// With `species`: a decaying parent forming a daughter, and a conservative copy of the parent's
// initial C (species 2); all three arrays are returned one after the other.
std::vector<double> run(int threads, const transport::DiffusivityParameters& d, bool species = false) {
  omp_set_num_threads(threads);
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<2>(1.2);
  for (int a = 0; a < 70; ++a)
    for (int b = 0; b < 70; ++b) {
      const double x = a + 0.5, y = b + 0.5;
      const double depth = x < 35.0 ? 2.0 : 1.0;
      f.add(x, y, kWaterDensity * depth / s, kWaterDensity * depth, 1.2, y < 30.0 ? 1.0 : 0.0);
    }
  if (species) {
    f.add_species({"conc_daughter", "conc_copy"});
    f.species_conc[1] = f.conc;
  }
  integrate::SimulationConfig config;
  if (species) config.species = {{"parent", "kg/m3", 0.2, 1, 0.7}, {"daughter", "kg/m3", 0.05, -1, 0.0},
                                 {"copy", "kg/m3", 0.0, -1, 0.0}};
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = config.walls.y_max = 70.0;
  config.manning = 0.03;
  config.reorder_every = 5;
  config.diffusivity = d;
  integrate::Simulation sim(std::move(f), config);
  sim.advance(1.5);
  EXPECT_GT(sim.transport_totals().calls, 0);
  std::vector<double> out;
  for (std::size_t k = 0; k < sim.species().size(); ++k) {
    const auto& c = sim.particles().concentration(k);
    out.insert(out.end(), c.begin(), c.begin() + static_cast<std::ptrdiff_t>(sim.fluid_count()));
  }
  return out;
}

void expect_identical(const transport::DiffusivityParameters& d, bool species = false) {
  const std::vector<double> a = run(1, d, species), b = run(2, d, species);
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

TEST(TransportThreads, SpeciesWithDecayAreIdenticalForOneAndTwoThreads) {
  expect_identical(transport::DiffusivityParameters::isotropic_constant(2.0), true);
  transport::DiffusivityParameters d;
  d.model = transport::DiffusivityModel::kElder;
  d.background = 0.01;
  expect_identical(d, true);
}

// The conservative copy diffuses exactly as a conservative species 0 would: the same bits as a
// one-pollutant run, with the isotropic and the flux-corrected tensor operators.
TEST(TransportThreads, ASpeciesDiffusesWithTheSameWeightsAsTheFirst) {
  transport::DiffusivityParameters elder;
  elder.model = transport::DiffusivityModel::kElder;
  elder.background = 0.01;
  for (const auto& d : {transport::DiffusivityParameters::isotropic_constant(2.0), elder}) {
    const std::vector<double> one = run(2, d), three = run(2, d, true);
    ASSERT_EQ(three.size(), 3 * one.size());
    for (std::size_t i = 0; i < one.size(); ++i) ASSERT_EQ(three[2 * one.size() + i], one[i]) << i;
  }
}

}  // namespace
