// Inflows into a still pool (issue 5): the volume the boundary delivers matches its hydrograph's
// integral, the particles that enter follow it, and the domain's water changes by exactly what
// entered - for a subcritical discharge hydrograph and a supercritical (Fr = 3) inflow.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "sphflood/integrate/simulation.hpp"
#include "support/particle_sets.hpp"

namespace {

using namespace sphflood;
using boundaries::OpenBoundary;
using boundaries::TimeSeries;

// A flat, frictionless pool 200 m x 50 m of still water 1 m deep, 5 m spacing, walls on three
// sides and an inflow across the west side (x = 0, 0 <= y <= 50).
constexpr double kLength = 200.0, kWidth = 50.0, kDx = 5.0, kDepth = 1.0;

particles::FluidParticles pool() {
  return sphflood::testing::square_lattice(
      {.dx = kDx, .x_hi = kLength, .y_hi = kWidth, .depth = [](double, double) { return kDepth; }});
}

integrate::SimulationConfig with_inflow(const OpenBoundary& inflow) {
  integrate::SimulationConfig c;
  c.walls.x_max = kLength;
  c.walls.y_min = 0.0;
  c.walls.y_max = kWidth;
  c.calibrate_masses = false;
  c.open_boundaries = {inflow};
  c.open_boundary_spacing = kDx;
  return c;
}

OpenBoundary west_line() {
  OpenBoundary b;
  b.name = "west";
  b.start = Vec2(0.0, kWidth);  // the domain (x > 0) on the left of start -> end
  b.end = Vec2(0.0, 0.0);
  return b;
}

struct Delivered {
  double line = 0.0, particles = 0.0, domain_change = 0.0;
  long subcritical = 0, supercritical = 0;
};

Delivered run(const OpenBoundary& b, double t_end) {
  integrate::Simulation sim(pool(), with_inflow(b));
  const double m0 = sim.water_mass();
  sim.advance(t_end);
  const auto& l = sim.open_boundaries()[0].ledger();
  return {l.line_volume, l.volume_in - l.volume_out, (sim.water_mass() + sim.removals().mass - m0) / kWaterDensity,
          l.subcritical_updates, l.supercritical_updates};
}

TEST(OpenInflow, SubcriticalDischargeHydrographDeliversItsIntegral) {
  OpenBoundary b = west_line();
  b.discharge = TimeSeries::table({0.0, 40.0, 120.0}, {0.0, 20.0, 10.0}, "hydrograph");  // m^3/s
  const double t_end = 100.0;
  const double exact = b.discharge->integral(0.0, t_end);  // 400 + 60 x 15 - ... = 1525 m^3
  const Delivered d = run(b, t_end);
  std::printf("[ measured ] subcritical hydrograph: line %.9g m3, particles %.6g m3, exact %.9g m3\n", d.line,
              d.particles, exact);
  EXPECT_NEAR(d.line, exact, 1e-6 * exact);  // the 1e-6
  // The particles follow with a lag of at most the buffer strip (2 x 5 m x 50 m x ~1 m = 500 m^3).
  EXPECT_NEAR(d.particles, exact, 500.0);
  EXPECT_NEAR(d.domain_change, d.particles, 1e-12 * exact);  // the domain changes by what entered
  EXPECT_GT(d.subcritical, 0);
  EXPECT_EQ(d.supercritical, 0);
}

TEST(OpenInflow, SupercriticalInflowImposesDepthAndVelocity) {
  OpenBoundary b = west_line();
  const double d_in = 0.5, u_in = 3.0 * std::sqrt(kGravity * d_in);  // Fr = 3
  b.depth = TimeSeries::constant(d_in);
  b.velocity = TimeSeries::constant(u_in);
  const double t_end = 30.0;
  const double exact = d_in * u_in * kWidth * t_end;
  const Delivered d = run(b, t_end);
  std::printf("[ measured ] supercritical inflow: line %.9g m3, particles %.6g m3, exact %.9g m3\n", d.line,
              d.particles, exact);
  EXPECT_NEAR(d.line, exact, 1e-6 * exact);
  EXPECT_NEAR(d.particles, exact, 2 * kDx * kWidth * d_in * 1.5);
  EXPECT_NEAR(d.domain_change, d.particles, 1e-12 * exact);
  EXPECT_GT(d.supercritical, 0);
}

}  // namespace
