// Validation: open boundaries (inflow/outflow buffer zones, formulation §4.2) in 1-D: uniform flow through a channel, and the correct against the original subcritical inflow invariant.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "record.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/verify/advection_diffusion_1d.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace {

using namespace sphflood;
using boundaries::OpenBoundary;
using boundaries::OpenBoundaryKind;
using boundaries::TimeSeries;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// A 1-D channel [0, length] of depth d and velocity u, spacing dx, h = 1.2 dx, flat and
// frictionless, inflow at x = 0 imposing (d, u) and a depth-imposed outflow at x = length.
integrate::SimulationConfig channel_config(double length, double d, double u, double dx) {
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.cfl = 0.4;
  config.calibrate_masses = false;  // lattice-sum masses; the buffers complete the lattice
  OpenBoundary in = OpenBoundary::point_1d(0.0, +1);
  in.name = "upstream";
  in.velocity = TimeSeries::constant(u);
  in.depth = TimeSeries::constant(d);
  in.concentration = TimeSeries::constant(1.0);
  OpenBoundary out = OpenBoundary::point_1d(length, -1);
  out.name = "downstream";
  out.kind = OpenBoundaryKind::kOutflow;
  out.depth = TimeSeries::constant(d);
  config.open_boundaries = {in, out};
  config.open_boundary_spacing = dx;
  return config;
}

particles::FluidParticles lattice(double length, double dx, double d, double u) {
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<1>(1.2);
  for (double x = 0.5 * dx; x < length; x += dx) {
    f.add(x, 0.0, kWaterDensity * d * dx / s, kWaterDensity * d, 1.2 * dx, 0.0);
    f.u.back() = u;
  }
  return f;
}

integrate::Simulation channel(double length, double dx, double d, double u) {
  return integrate::Simulation(lattice(length, dx, d, u), channel_config(length, d, u, dx));
}

// The seed's §3.1 channel (u = 2 m/s, d = 1 m, Fr = 0.64, dx = 1 m) on a 1 km domain instead of
// 10 km (CI time): after 2600 s (five transits) depth and velocity stay within 0.5 %.
TEST(OpenBoundaries, UniformFlowThroughInflowAndOutflow) {
  const auto start = std::chrono::steady_clock::now();
  const double L = 1000.0, d = 1.0, u = 2.0;
  integrate::Simulation sim = channel(L, 1.0, d, u);
  const double m0 = sim.water_mass();
  double worst_d = 0.0, worst_u = 0.0;
  const double t_end = 2600.0;
  while (sim.time() < t_end) {
    sim.advance_step(t_end);
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      worst_d = std::max(worst_d, std::abs(p.depth[i] - d) / d);
      worst_u = std::max(worst_u, std::abs(p.u_full[i] - u) / u);
    }
    ASSERT_LT(worst_d, 0.05) << "t = " << sim.time();
  }
  const auto& zin = sim.open_boundaries()[0].ledger();
  const auto& zout = sim.open_boundaries()[1].ledger();
  const double net = (zin.volume_in - zin.volume_out + zout.volume_in - zout.volume_out) * kWaterDensity;
  const double balance = std::abs(sim.water_mass() - m0 - net) / m0;
  std::printf("uniform open channel: max |d - 1| %.3g, max |u - 2| / 2 %.3g, in %ld out %ld particles, balance %.2e\n",
              worst_d, worst_u, zin.particles_in, zout.particles_out, balance);
  validation::record("open_boundaries_uniform_1d", 1, 1.0, sim.fluid_count(), sim.steps(), seconds_since(start),
                     "max_rel_depth=" + validation::fmt("%.2e", worst_d) + " max_rel_velocity=" +
                         validation::fmt("%.2e", worst_u) + " volume_balance=" + validation::fmt("%.1e", balance),
                     "<= 5e-3 (issue 5), balance <= 1e-9");
  EXPECT_LE(worst_d, 5e-3);
  EXPECT_LE(worst_u, 5e-3);
  EXPECT_LE(balance, 1e-9);
  EXPECT_EQ(zin.regime, boundaries::FlowRegime::kSubcritical);
  EXPECT_NEAR(static_cast<double>(zin.particles_in), u * t_end, 2.0);
  // The inflow carries C = 1 (D = 0): the pollutant balance closes through the boundary terms.
  EXPECT_LE(std::abs(sim.pollutant_balance().relative_residual()), 1e-12);
}

// Formulation §4.2: the subcritical inflow keeps the outgoing invariant u - 2c. A velocity
// u_p = 0.5 m/s imposed (no depth) on a still pool of 1 m acts as a piston: a bore runs into the
// pool with the state behind it given by Rankine-Hugoniot, u_p = (d1 - d0) sqrt(g (d1 + d0) /
// (2 d1 d0)), d1 = 1.1656 m. The correct invariant gives that depth at the boundary from the
// first step (the simple-wave value 1.1659 m, equal to second order in the bore strength);
// SWE-SPHysics' sign (u_I - u_bc) first lowers the surface while pushing water in (0.92 m).
// Once the water next to the line moves at u_p the two forms coincide (the jump u_bc - u_I
// vanishes), which is why the mistake is transient here and invisible in steady inflows.
double bore_depth(double d0, double u_p) {
  double lo = d0, hi = 4.0 * d0;
  for (int it = 0; it < 200; ++it) {
    const double d1 = 0.5 * (lo + hi);
    const double up = (d1 - d0) * std::sqrt(kGravity * (d1 + d0) / (2.0 * d1 * d0));
    (up < u_p ? lo : hi) = d1;
  }
  return 0.5 * (lo + hi);
}

struct PistonResult {
  double worst_early = 0.0;  // max |d_buffer - d1| / d1 over the first 2 s
  double behind = 0.0;       // mean fluid depth on 10-60 m at 40 s
  long steps = 0;
  std::size_t n = 0;
};

PistonResult piston(boundaries::SubcriticalInvariant invariant, double d1) {
  const double L = 400.0, d0 = 1.0, u_p = 0.5;
  auto config = channel_config(L, d0, u_p, 1.0);
  config.open_boundaries[0].depth.reset();  // only the velocity is imposed
  config.open_boundary_invariant = invariant;
  integrate::Simulation sim(lattice(L, 1.0, d0, 0.0), config);
  PistonResult r;
  while (sim.time() < 2.0) {
    sim.advance_step(2.0);
    const auto& b = sim.open_boundaries()[0].particles();
    for (std::size_t o = 0; o < b.size(); ++o) r.worst_early = std::max(r.worst_early, std::abs(b.depth[o] - d1) / d1);
  }
  sim.advance(40.0);  // the bore is near x = 150 m; the outflow at 400 m is untouched
  double sum = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i)
    if (sim.particles().x[i] > 10.0 && sim.particles().x[i] < 60.0) sum += sim.particles().depth[i], ++count;
  r.behind = sum / count;
  r.steps = sim.steps();
  r.n = sim.fluid_count();
  return r;
}

TEST(OpenBoundaries, SubcriticalInflowInvariantAgainstTheOriginalCode) {
  const auto start = std::chrono::steady_clock::now();
  const double d1 = bore_depth(1.0, 0.5);
  const PistonResult right = piston(boundaries::SubcriticalInvariant::kCharacteristic, d1);
  const PistonResult wrong = piston(boundaries::SubcriticalInvariant::kOriginalCode, d1);
  const double e_right = std::abs(right.behind - d1) / d1, e_wrong = std::abs(wrong.behind - d1) / d1;
  std::printf("piston inflow: exact d1 %.4f m; boundary depth over the first 2 s within %.2e (correct) and %.2e "
              "(original); behind the bore at 40 s %.4f m (%.1e) and %.4f m (%.1e)\n",
              d1, right.worst_early, wrong.worst_early, right.behind, e_right, wrong.behind, e_wrong);
  validation::record("open_boundaries_subcritical_invariant", 1, 1.0, right.n, right.steps + wrong.steps,
                     seconds_since(start),
                     "early_boundary_error_correct=" + validation::fmt("%.2e", right.worst_early) +
                         " early_boundary_error_original=" + validation::fmt("%.2e", wrong.worst_early) +
                         " behind_bore_error=" + validation::fmt("%.1e", e_right),
                     "correct: early <= 6e-2, behind <= 1e-2; original: early >= 0.15");
  // The correct form's early error (4.7 % measured, at the rear layer while the water next to
  // the line is still accelerating) against 22 % for the original sign.
  EXPECT_LE(right.worst_early, 0.06);
  EXPECT_GE(wrong.worst_early, 0.15);
  EXPECT_LE(e_right, 0.01);
  EXPECT_LE(e_wrong, 0.01);  // the transient leaves no trace here (see above)
}

// Formulation §9.2: the time-continuous inflow source (C = 1 carried in from t = 0) against
// Ogata-Banks, D = 5 m^2/s at t = 1300 s, on a 3.2 km channel (the front is at 2.6 km).
// The buffers carry no diffusive flux (row_source -1): C enters by advection only.
TEST(OpenBoundaries, InflowSourceMatchesOgataBanks) {
  const auto start = std::chrono::steady_clock::now();
  const double L = 3200.0, D = 5.0, t = 1300.0;
  auto config = channel_config(L, 1.0, 2.0, 1.0);
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  integrate::Simulation sim(lattice(L, 1.0, 1.0, 2.0), config);
  sim.advance(t);
  const verify::OgataBanks1D exact{1.0, 2.0, D};
  std::vector<double> num, ex;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(sim.particles().conc[i]);
    ex.push_back(exact.concentration(sim.particles().x[i], t));
  }
  const double e1 = verify::error_norms(num, ex).e1;
  std::printf("Ogata-Banks D = 5, t = 1300 s: E1(C) = %.3e\n", e1);
  validation::record("open_boundaries_ogata_banks_D5_t1300", 1, 1.0, sim.fluid_count(), sim.steps(),
                     seconds_since(start), "E1(C)=" + validation::fmt("%.2e", e1), "<= 0.02 (issue 5)");
  EXPECT_LE(e1, 0.02);
  EXPECT_LE(std::abs(sim.pollutant_balance().relative_residual()), 1e-10);
}

}  // namespace
