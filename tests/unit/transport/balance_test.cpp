// The pollutant mass balance of a run with sources, diffusion and particles leaving the domain.
#include <gtest/gtest.h>

#include <cmath>

#include "sphflood/integrate/simulation.hpp"
#include "support/particle_sets.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::square_lattice;

TEST(PollutantBalance, ClosesWithSourcesDiffusionAndOutflow) {
  // A 200 m x 40 m sheet, 1 m deep, moving at 1 m/s towards x = 200 m where particles leave the
  // domain box; walls at y = 0 and 40 m. An initial patch, a later instantaneous disc and a
  // continuous source (0.5 kg/s over [2, 12] s) near the outlet; D = 2 m^2/s, implicit diffusion.
  particles::FluidParticles f = square_lattice(
      {.dx = 2.0, .x_hi = 200.0, .y_hi = 40.0, .conc = [](double x, double) { return x > 20.0 && x < 40.0 ? 0.3 : 0.0; },
       .u = 1.0});
  integrate::SimulationConfig config;
  config.walls.y_min = 0.0;
  config.walls.y_max = 40.0;
  config.x_hi = 200.0;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(2.0);
  config.diffusion.stepping = transport::DiffusionStepping::kImplicit;
  config.sources.push_back(transport::Source::instantaneous("disc", transport::Disc{Vec2(100, 20), 8.0}, 2.0, 3.0));
  config.sources.push_back(
      transport::Source::continuous("outfall", transport::Disc{Vec2(185, 20), 6.0}, 0.5, 2.0, 12.0));
  integrate::Simulation sim(std::move(f), config);
  const double initial = sim.pollutant_mass();
  sim.advance(30.0);
  const auto b = sim.pollutant_balance();
  EXPECT_DOUBLE_EQ(b.initial, initial);
  // Injected: the continuous source's 0.5 kg/s x 10 s exactly, plus the disc's release.
  EXPECT_NEAR(sim.source_ledger().per_source[1].injected_kg, 5.0, 1e-12 * 5.0);
  EXPECT_GT(sim.source_ledger().per_source[0].injected_kg, 0.0);
  EXPECT_GT(b.removed, 1.0);  // most of the outfall's pollutant left through x = 200 m
  EXPECT_GT(sim.removals().count(), 100u);
  EXPECT_GT(sim.transport_totals().implicit_steps, 0);
  // The requirement: the balance closes to 1e-10 relative (measured ~1e-15).
  EXPECT_LT(std::abs(b.relative_residual()), 1e-10);
  std::printf("balance: initial %.6f injected %.6f in %.6f removed %.6f guard %.1e residual %.1e\n", b.initial,
              b.injected, b.in_domain, b.removed, b.guard, b.relative_residual());
}

}  // namespace
