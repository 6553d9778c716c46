// First-order decay and the Bateman step: exactness over a step and over many, positivity, the
// ledger of a few particles, and a run whose species balances close with decay and diffusion.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/transport/decay.hpp"
#include "support/particle_sets.hpp"

namespace {

using namespace sphflood;
using transport::Species;
using sphflood::testing::square_lattice;

// Bateman's closed form for a parent starting at c_p, a daughter at 0 [Bateman 1910].
double bateman_exact(double c_p, double kp, double kd, double y, double t) {
  return y * c_p * kp / (kd - kp) * (std::exp(-kp * t) - std::exp(-kd * t));
}

TEST(DecayStep, IsExactFirstOrderDecay) {
  const double k = 2e-4, dt = 37.0;
  EXPECT_NEAR(transport::decay_step(3.0, k, dt), 3.0 * std::exp(-k * dt), 1e-15 * 3.0);
  // Tiny k dt: 1 - exp(-k dt) = x - x^2 / 2 + ... by expm1 keeps its digits (a plain 1 - exp(-x)
  // would be off by ~1e-16 absolute, here 1e-4 relative).
  EXPECT_NEAR(transport::decay_fraction(1e-12, 1.0), 1e-12 - 0.5e-24, 1e-27);
  // Huge k dt: all gone, never negative.
  EXPECT_EQ(transport::decay_step(5.0, 1e3, 1e3), 0.0);
  EXPECT_GE(transport::decay_step(5.0, 1.0, 40.0), 0.0);
  // No decay: C unchanged bit for bit.
  EXPECT_EQ(transport::decay_step(0.123456789, 0.0, 10.0), 0.123456789);
  EXPECT_NEAR(transport::arrhenius_rate(1e-5, 1.047, 10.0), 1e-5 * std::pow(1.047, -10.0), 1e-20);
  EXPECT_EQ(transport::arrhenius_rate(1e-5, 1.047, 20.0), 1e-5);
}

TEST(BatemanStep, MatchesTheClosedFormAndItsLimits) {
  const double kp = 3e-4, kd = 1e-4, y = 0.7, dt = 500.0;
  EXPECT_NEAR(transport::bateman_step(2.0, kp, kd, y, dt), bateman_exact(2.0, kp, kd, y, dt), 1e-14);
  // A daughter faster than its parent: the same formula with the roles of the exponentials swapped.
  EXPECT_NEAR(transport::bateman_step(2.0, kd, kp, y, dt), bateman_exact(2.0, kd, kp, y, dt), 1e-14);
  // Equal rates: y c k t exp(-k t), and continuous into it from nearby rates.
  EXPECT_NEAR(transport::bateman_step(2.0, kp, kp, y, dt), y * 2.0 * kp * dt * std::exp(-kp * dt), 1e-15);
  // A relative change of 1e-9 in k_d moves the result by about k_d dt 1e-9 = 1.5e-10 relative.
  const double equal = transport::bateman_step(2.0, kp, kp, y, dt);
  EXPECT_NEAR(transport::bateman_step(2.0, kp, kp * (1.0 + 1e-9), y, dt), equal, 2e-10 * equal);
  EXPECT_NEAR(transport::bateman_step(2.0, kp, kp * (1.0 - 1e-9), y, dt), equal, 2e-10 * equal);
  // A stable daughter: y c (1 - exp(-k_p dt)), all the parent's loss times the yield.
  EXPECT_NEAR(transport::bateman_step(2.0, kp, 0.0, y, dt), y * 2.0 * -std::expm1(-kp * dt), 1e-15);
  // Rates far apart and a long step: no overflow, no negative value.
  const double far = transport::bateman_step(1.0, 10.0, 1e-9, 1.0, 1e4);
  EXPECT_TRUE(std::isfinite(far));
  EXPECT_GE(far, 0.0);
}

// Three particles of different masses, a parent forming a daughter and a third, conservative
// species set apart: many exact steps give the closed forms at the end (each step is exact, so
// their product is), and each step's ledger (decayed, produced) equals the change of each
// species' mass.
TEST(DecaySpecies, StepsComposeExactlyAndTheLedgerMatchesTheParticles) {
  particles::FluidParticles f;
  for (int i = 0; i < 3; ++i) f.add(i, 0.0, 1000.0 * (1 + i), 1000.0, 1.2, 1.0 + i);
  f.add_species({"conc_b", "conc_c"});
  for (std::size_t i = 0; i < 3; ++i) f.species_conc[1][i] = 0.25;
  const double kp = 2e-3, kd = 5e-4;
  const std::vector<Species> species{{"a", "kg/m3", kp, 1, 0.5}, {"b", "kg/m3", kd, -1, 0.0}, {"c", "kg/m3", 0.0, -1, 0.0}};
  transport::DecayStep step;
  const auto mass = [&](std::size_t s) {
    double m = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) m += f.mass[i] / kWaterDensity * f.concentration(s)[i];
    return m;
  };
  const double dt = 10.0;
  for (int k = 0; k < 100; ++k) {
    double before[3] = {mass(0), mass(1), mass(2)};
    transport::decay_species(f, f.size(), species, dt, step);
    for (std::size_t s = 0; s < 3; ++s) {
      const double change = mass(s) - before[s];
      EXPECT_NEAR(change, step.produced[s] - step.decayed[s], 1e-14) << "species " << s << " step " << k;
    }
    EXPECT_EQ(step.produced[0], 0.0);  // the head of the chain has no parent
    EXPECT_EQ(step.decayed[2], 0.0);   // conservative
  }
  const double t = 100 * dt;
  for (std::size_t i = 0; i < 3; ++i) {
    const double c0 = 1.0 + static_cast<double>(i);
    // 1e-14: 100 steps of a few roundings each on values of order 1.
    EXPECT_NEAR(f.conc[i], c0 * std::exp(-kp * t), 1e-14 * c0);
    EXPECT_NEAR(f.species_conc[0][i], bateman_exact(c0, kp, kd, 0.5, t), 1e-14 * c0);
    EXPECT_EQ(f.species_conc[1][i], 0.25);
    for (std::size_t s = 0; s < 3; ++s) EXPECT_GE(f.concentration(s)[i], 0.0);
  }
}

// A stable daughter holds exactly the yield times what its parent lost.
TEST(DecaySpecies, StableDaughterHoldsTheParentsLoss) {
  particles::FluidParticles f;
  f.add(0.0, 0.0, 1000.0, 1000.0, 1.2, 2.0);
  f.add_species({"conc_b"});
  const std::vector<Species> species{{"a", "kg/m3", 1e-3, 1, 0.5}, {"b", "kg/m3", 0.0, -1, 0.0}};
  transport::DecayStep step;
  for (int k = 0; k < 50; ++k) transport::decay_species(f, 1, species, 20.0, step);
  EXPECT_NEAR(f.species_conc[0][0], 0.5 * (2.0 - f.conc[0]), 1e-14);
}

TEST(DecaySpecies, ConservativeSpeciesAreUntouched) {
  particles::FluidParticles f;
  for (int i = 0; i < 4; ++i) f.add(i, 0.0, 1000.0, 1000.0, 1.2, 0.1 * (i + 1));
  const std::vector<double> before = f.conc;
  transport::DecayStep step;
  transport::decay_species(f, f.size(), {Species{}}, 3.0, step);
  EXPECT_EQ(f.conc, before);
  EXPECT_FALSE(transport::any_decay({Species{}}));
}

// A 2-D sheet at rest with D = 2 m^2/s (explicit and implicit stepping), a decaying parent
// forming a daughter, a continuous source of the daughter and an instantaneous one of the
// parent: every species' balance closes to round-off and no C goes negative.
TEST(DecaySpecies, RunBalancesCloseWithDiffusionAndSources) {
  for (const auto stepping : {transport::DiffusionStepping::kExplicit, transport::DiffusionStepping::kImplicit}) {
    particles::FluidParticles f = square_lattice(
        {.dx = 2.0, .x_hi = 60.0, .y_hi = 40.0, .conc = [](double x, double) { return x > 20.0 && x < 30.0 ? 0.3 : 0.0; }});
    integrate::SimulationConfig config;
    config.walls.x_min = config.walls.y_min = 0.0;
    config.walls.x_max = 60.0;
    config.walls.y_max = 40.0;
    config.diffusivity = transport::DiffusivityParameters::isotropic_constant(2.0);
    config.diffusion.stepping = stepping;
    config.species = {{"parent", "kg/m3", 1e-2, 1, 0.9}, {"daughter", "kg/m3", 3e-3, -1, 0.0}};
    config.sources.push_back(transport::Source::instantaneous("spike", transport::Disc{Vec2(45, 20), 6.0}, 2.0, 1.0));
    auto feed = transport::Source::continuous("feed", transport::Disc{Vec2(10, 20), 5.0}, 0.2, 0.5, 4.0);
    feed.species = 1;
    config.sources.push_back(feed);
    integrate::Simulation sim(std::move(f), config);
    while (sim.time() < 8.0) {
      sim.advance_step(8.0);
      for (std::size_t sp = 0; sp < 2; ++sp) {
        const auto b = sim.pollutant_balance(sp);
        // Measured ~1e-16; the issue asks 1e-12.
        ASSERT_LT(std::abs(b.relative_residual()), 1e-12) << "species " << sp << " at t = " << sim.time();
        const auto& c = sim.particles().concentration(sp);
        ASSERT_GE(*std::min_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(sim.fluid_count())), 0.0);
      }
    }
    const auto parent = sim.pollutant_balance(0), daughter = sim.pollutant_balance(1);
    EXPECT_GT(parent.decayed, 0.0);
    EXPECT_NEAR(daughter.injected, 0.2 * 3.5, 1e-12);  // the feed's 0.2 kg/s over [0.5, 4] s
    EXPECT_GT(daughter.produced, 0.0);
    EXPECT_GT(sim.transport_totals().calls, 0);
  }
}

// Particles leaving the domain box carry every species out: the removed mass of each species
// closes its balance (the sheet of PollutantBalance.ClosesWithSourcesDiffusionAndOutflow).
TEST(DecaySpecies, RemovedParticlesCarryEverySpeciesOut) {
  particles::FluidParticles f = square_lattice(
      {.dx = 2.0, .x_hi = 80.0, .y_hi = 20.0, .conc = [](double x, double) { return x > 50.0 && x < 70.0 ? 0.4 : 0.0; },
       .u = 1.0});
  integrate::SimulationConfig config;
  config.walls.y_min = 0.0;
  config.walls.y_max = 20.0;
  config.x_hi = 80.0;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(1.0);
  config.species = {{"parent", "kg/m3", 0.05, 1, 1.0}, {"daughter", "kg/m3", 0.0, -1, 0.0}};
  integrate::Simulation sim(std::move(f), config);
  sim.advance(15.0);
  const auto parent = sim.pollutant_balance(0), daughter = sim.pollutant_balance(1);
  EXPECT_GT(sim.removals().count(), 50u);
  EXPECT_GT(parent.removed, 0.0);
  EXPECT_GT(daughter.removed, 0.0);
  // Measured ~1e-16; the issue asks 1e-12.
  EXPECT_LT(std::abs(parent.relative_residual()), 1e-12);
  EXPECT_LT(std::abs(daughter.relative_residual()), 1e-12);
  // A stable daughter with yield 1: parent and daughter together keep the initial mass.
  EXPECT_NEAR(parent.in_domain + parent.removed + daughter.in_domain + daughter.removed, parent.initial,
              1e-12 * parent.initial);
}

}  // namespace
