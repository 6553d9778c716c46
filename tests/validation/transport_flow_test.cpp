// Validation: pollutant advection-diffusion in uniform flow on periodic domains (1-D box source,
// 2-D disc, isotropic and flow-aligned D) and the stiff D = 1e4 m^2/s channel [formulation §9].
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "record.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/verify/advection_diffusion_1d.hpp"
#include "sphflood/verify/disc_source_2d.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace {

using namespace sphflood;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Advances to t_end one step at a time, asserting at every step that C stays within
// [0, c_max] and that the pollutant mass stays at m0 (closed periodic domain, 1e-12 relative).
void advance_checked(integrate::Simulation& sim, double t_end, double c_max, double m0) {
  while (sim.time() < t_end) {
    sim.advance_step(t_end);
    const auto& c = sim.particles().conc;
    const auto [lo, hi] = std::minmax_element(c.begin(), c.begin() + sim.fluid_count());
    ASSERT_GE(*lo, 0.0) << "t = " << sim.time();
    ASSERT_LE(*hi, c_max) << "t = " << sim.time();
    ASSERT_NEAR(sim.pollutant_mass(), m0, 1e-12 * m0) << "t = " << sim.time();
  }
}

// ---------------------------------------------------------------------------------------------
// 1-D box source [formulation §9.1]: u = 2 m/s, depth 1 m, flat frictionless bed, periodic
// domain [0, 4000) m, C = 1 on [1000, 2000] m. The exact periodic solution is the free-space
// erf solution summed over the images x + k L (|k| <= 3 is far more than enough).
constexpr double kBoxL = 4000.0, kBoxA = 1000.0, kBoxB = 2000.0, kBoxU = 2.0;

double box_exact(double x, double t, double D) {
  const verify::BoxSource1D box{kBoxA, kBoxB, 1.0, kBoxU, D};
  double c = 0.0;
  for (int k = -3; k <= 3; ++k) c += box.concentration(x + k * kBoxL, t);
  return c;
}

integrate::Simulation box_simulation(double D, double dx) {
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<1>(1.2);
  for (double x = 0.5 * dx; x < kBoxL; x += dx) {
    f.add(x, 0.0, kWaterDensity * dx / s, kWaterDensity, 1.2 * dx, x >= kBoxA && x <= kBoxB ? 1.0 : 0.0);
    f.u.back() = kBoxU;
  }
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.periodic.x = true;
  config.periodic.x_lo = 0.0;
  config.periodic.x_hi = kBoxL;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  // Uniform flow over a flat bed: CFL 0.4 (the upper end of formulation §5's range) keeps it
  // exactly uniform and halves the run time; the diffusion sub-steps are set by their own bound.
  config.cfl = 0.4;
  return integrate::Simulation(std::move(f), config);
}

double box_e1(const integrate::Simulation& sim, double D) {
  std::vector<double> num, ex;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(box_exact(p.x[i], sim.time(), D));
  }
  return verify::error_norms(num, ex).e1;
}

TEST(BoxInUniformFlow, NoDiffusionKeepsEveryConcentration) {
  const double dx = 1.0;
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim = box_simulation(0.0, dx);
  const std::vector<double> c0(sim.particles().conc.begin(), sim.particles().conc.begin() + sim.fluid_count());
  for (double t : {1300.0, 2600.0}) {
    advance_checked(sim, t, 1.0, sim.pollutant_mass());
    // D = 0: no diffusion work at all, and every particle keeps its C bit for bit.
    EXPECT_EQ(sim.transport_totals().calls, 0);
    const auto& p = sim.particles();
    // The box edges: the particles with C = 1, measured from x_a + u t around the period, lie
    // within [-dx, (x_b - x_a) + dx].
    double lo = kBoxL, hi = -kBoxL;
    std::size_t ones = 0;
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      ASSERT_TRUE(p.conc[i] == 0.0 || p.conc[i] == 1.0);
      if (p.conc[i] != 1.0) continue;
      ++ones;
      // Offset from x_a + u t, taken into [-L/2, L/2) (the box occupies [0, 1000] of it).
      double s = std::fmod(p.x[i] - (kBoxA + kBoxU * t), kBoxL);
      if (s < -0.5 * kBoxL) s += kBoxL;
      if (s >= 0.5 * kBoxL) s -= kBoxL;
      lo = std::min(lo, s);
      hi = std::max(hi, s);
    }
    EXPECT_EQ(ones, static_cast<std::size_t>(std::count(c0.begin(), c0.end(), 1.0)));
    std::printf("box D 0, t %g s: C = 1 spans [%.3f, %.3f] m about x_a + u t (box %g m)\n", t, lo, hi,
                kBoxB - kBoxA);
    EXPECT_GE(lo, -dx);
    EXPECT_LE(hi, kBoxB - kBoxA + dx);
    EXPECT_LE(lo, dx);
    EXPECT_GE(hi, kBoxB - kBoxA - dx);
    validation::record("1-D box in uniform flow u 2 m/s, D 0, t " + validation::fmt("%g", t) + " s", 1, dx,
                       sim.fluid_count(), sim.steps(), seconds_since(start),
                       "C unchanged per particle; edges at " + validation::fmt("%.2f", lo) + " / " +
                           validation::fmt("%.2f", hi - (kBoxB - kBoxA)) + " m from x + u t",
                       "C exact, edges within 1 spacing");
  }
}

// Runs the 1 m case to 1300 and 2600 s; returns E1 at 1300 s.
double box_with_diffusion(double D) {
  const double dx = 1.0;
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim = box_simulation(D, dx);
  const double m0 = sim.pollutant_mass();
  double e1_first = 0.0;
  for (double t : {1300.0, 2600.0}) {
    advance_checked(sim, t, 1.0, m0);
    const double e1 = box_e1(sim, D);
    if (t == 1300.0) e1_first = e1;
    const double mass_error = std::abs(sim.pollutant_mass() - m0) / m0;
    std::printf("box D %g, t %g s: E1(C) %.5f, mass error %.1e, %ld steps, %ld sub-steps, %.1f s\n", D, t, e1,
                mass_error, sim.steps(), sim.transport_totals().explicit_substeps, seconds_since(start));
    validation::record("1-D box in uniform flow u 2 m/s, D " + validation::fmt("%g", D) + " m2/s, t " +
                           validation::fmt("%g", t) + " s",
                       1, dx, sim.fluid_count(), sim.steps(), seconds_since(start),
                       "E1(C) " + validation::fmt("%.2e", e1) + ", mass error " + validation::fmt("%.1e", mass_error),
                       "E1(C) <= 0.01, mass 1e-12, 0 <= C <= 1 every step");
    EXPECT_LE(e1, 0.01) << "t = " << t;  // the target for D = 5 and 50
  }
  return e1_first;
}

TEST(BoxInUniformFlow, DiffusionFiftyMatchesErf) { box_with_diffusion(50.0); }

TEST(BoxInUniformFlow, DiffusionFiveMatchesErfAndConverges) {
  // Convergence at t = 1300 s over spacings 4, 2, 1 m (the 1 m run is the main case); the
  // observed orders are printed and recorded.
  std::vector<double> errors;
  for (double dx : {4.0, 2.0}) {
    const auto start = std::chrono::steady_clock::now();
    integrate::Simulation sim = box_simulation(5.0, dx);
    sim.advance(1300.0);
    errors.push_back(box_e1(sim, 5.0));
    std::printf("box D 5 convergence, dx %g: E1(C) %.5f, %.1f s\n", dx, errors.back(), seconds_since(start));
    validation::record("1-D box in uniform flow, D 5 m2/s, t 1300 s (convergence)", 1, dx, sim.fluid_count(),
                       sim.steps(), seconds_since(start), "E1(C) " + validation::fmt("%.2e", errors.back()),
                       "decreasing with dx");
  }
  errors.push_back(box_with_diffusion(5.0));
  const double order_a = std::log2(errors[0] / errors[1]), order_b = std::log2(errors[1] / errors[2]);
  std::printf("box D 5 observed order: %.2f (4 -> 2 m), %.2f (2 -> 1 m)\n", order_a, order_b);
  validation::record("1-D box in uniform flow, D 5 m2/s, t 1300 s: observed order", 1, 1.0, 0, 0, 0.0,
                     "order " + validation::fmt("%.2f", order_a) + " (4 -> 2 m), " + validation::fmt("%.2f", order_b) +
                         " (2 -> 1 m)",
                     "E1 decreasing");
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[2], errors[1]);
}

// ---------------------------------------------------------------------------------------------
// 2-D disc [formulation §9.4]: R = 50 m, C0 = 1, uniform flow of 1 m/s at 30 degrees to the
// particle lattice, depth 1 m, doubly periodic 400 m x 400 m box, spacing 2.5 m, t = 60 s. The
// exact periodic solution is the free-plane one summed over the 3 x 3 nearest images.
struct DiscResult {
  double e1 = 0.0, peak = 0.0, peak_exact = 0.0;
};

DiscResult disc_run(double d_long, double d_trans, const std::string& label) {
  const double dx = 2.5, L = 400.0, t_end = 60.0, speed = 1.0, angle = std::numbers::pi / 6.0;
  const Vec2 velocity(speed * std::cos(angle), speed * std::sin(angle));
  const Vec2 centre(150.0, 150.0);
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<2>(1.2);
  for (double x = 0.5 * dx; x < L; x += dx)
    for (double y = 0.5 * dx; y < L; y += dx) {
      f.add(x, y, kWaterDensity * dx * dx / s, kWaterDensity, 1.2 * dx,
            (Vec2(x, y) - centre).norm() <= 50.0 ? 1.0 : 0.0);
      f.u.back() = velocity.x();
      f.v.back() = velocity.y();
    }
  integrate::SimulationConfig config;
  config.periodic.x = config.periodic.y = true;
  config.periodic.x_hi = config.periodic.y_hi = L;
  config.diffusivity = transport::DiffusivityParameters::flow_aligned(d_long, d_trans);
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config);
  const double m0 = sim.pollutant_mass();
  advance_checked(sim, t_end, 1.0, m0);
  const double wall = seconds_since(start);
  verify::DiscSource2D exact;
  exact.radius = 50.0;
  exact.centre = centre;
  exact.velocity = velocity;
  exact.d_long = d_long;
  exact.d_trans = d_trans;
  const auto periodic_exact = [&](double x, double y) {
    double c = 0.0;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) c += exact.concentration(x + a * L, y + b * L, t_end);
    return c;
  };
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  DiscResult r;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(periodic_exact(p.x[i], p.y[i]));
    r.peak = std::max(r.peak, p.conc[i]);
  }
  const Vec2 moved = centre + t_end * velocity;
  r.peak_exact = periodic_exact(moved.x(), moved.y());
  r.e1 = verify::error_norms(num, ex).e1;
  const auto& tt = sim.transport_totals();
  std::printf("disc %s: E1(C) %.5f, peak %.4f (exact %.4f), %zu particles, %ld steps, %ld sub-steps, tensor steps %ld, %.1f s\n",
              label.c_str(), r.e1, r.peak, r.peak_exact, sim.fluid_count(), sim.steps(), tt.explicit_substeps,
              tt.tensor_steps, wall);
  validation::record("2-D disc R 50 m in uniform flow 1 m/s at 30 deg, " + label + ", t 60 s", 2, dx,
                     sim.fluid_count(), sim.steps(), wall,
                     "E1(C) " + validation::fmt("%.4f", r.e1) + ", peak " + validation::fmt("%.4f", r.peak) +
                         " (exact " + validation::fmt("%.4f", r.peak_exact) + ")",
                     "E1(C) <= 0.03, peak within 2 %, mass 1e-12, 0 <= C <= 1 every step");
  return r;
}

TEST(DiscInUniformFlow, IsotropicDiffusion) {
  const DiscResult r = disc_run(10.0, 10.0, "D 10 m2/s");
  EXPECT_LE(r.e1, 0.03);
  EXPECT_NEAR(r.peak, r.peak_exact, 0.02 * r.peak_exact);
}

TEST(DiscInUniformFlow, FlowAlignedTensorDiffusion) {
  const DiscResult r = disc_run(20.0, 2.0, "D_L 20, D_T 2 m2/s");
  EXPECT_LE(r.e1, 0.03);
  EXPECT_NEAR(r.peak, r.peak_exact, 0.02 * r.peak_exact);
}

// ---------------------------------------------------------------------------------------------
// Stiff: the seed paper's D = 1e4 m^2/s on its 1200 m x 400 m channel (walls at y = 0, 400 m,
// periodic in x in place of its inflow/outflow; flat frictionless bed; u = 2.9 m/s, depth 5 m)
// at 5 m spacing for 300 s, disc R = 50 m at (200, 200) m. The explicit bound is ~1e-3 s
// against a flow step of ~0.1 s; auto stepping goes implicit. By 300 s (D t / L^2 = 2) the
// periodic channel is fully mixed: C -> pi R^2 / (L W) everywhere (to ~e^{-80}).
TEST(StiffDiffusion, SeedChannelRunsFastPositiveAndConservative) {
  const double dx = 5.0, L = 1200.0, W = 400.0, t_end = 300.0;
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<2>(1.2);
  for (double x = 0.5 * dx; x < L; x += dx)
    for (double y = 0.5 * dx; y < W; y += dx) {
      f.add(x, y, kWaterDensity * 5.0 * dx * dx / s, kWaterDensity * 5.0, 1.2 * dx,
            std::hypot(x - 200.0, y - 200.0) <= 50.0 ? 1.0 : 0.0);
      f.u.back() = 2.9;
    }
  integrate::SimulationConfig config;
  config.periodic.x = true;
  config.periodic.x_hi = L;
  config.walls.y_min = 0.0;
  config.walls.y_max = W;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(1e4);
  config.cfl = 0.4;  // uniform flow on a flat bed (as in the 1-D box cases)
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config);
  const double m0 = sim.pollutant_mass();
  double mean = 0.0, volume = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) volume += sim.particles().mass[i] / kWaterDensity;
  mean = m0 / volume;
  double c_max0 = 1.0;
  while (sim.time() < t_end) {
    sim.advance_step(t_end);
    const auto& c = sim.particles().conc;
    const auto [lo, hi] = std::minmax_element(c.begin(), c.begin() + sim.fluid_count());
    ASSERT_GE(*lo, 0.0) << "t = " << sim.time();
    ASSERT_LE(*hi, c_max0) << "t = " << sim.time();
    ASSERT_TRUE(std::isfinite(*hi));
    // Mass: exchanges are antisymmetric; the implicit round-off guard is part of the balance.
    ASSERT_NEAR(sim.pollutant_mass() - sim.transport_totals().clamp_mass, m0, 1e-12 * m0);
  }
  const double wall = seconds_since(start);
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) num.push_back(p.conc[i]), ex.push_back(mean);
  const double e1 = verify::error_norms(num, ex).e1;
  const auto& tt = sim.transport_totals();
  const double mass_error = std::abs(sim.pollutant_mass() - m0) / m0;
  std::printf("stiff D 1e4: E1(C) vs mixed %.2e, mass error %.1e, clamp %.1e kg, %ld steps, %ld implicit (%ld CG iterations), %.1f s\n",
              e1, mass_error, tt.clamp_mass, sim.steps(), tt.implicit_steps, tt.cg_iterations, wall);
  validation::record("Stiff D 1e4 m2/s, 1200 x 400 m channel, t 300 s", 2, dx, sim.fluid_count(), sim.steps(), wall,
                     "implicit steps " + validation::fmt("%.0f", static_cast<double>(tt.implicit_steps)) + ", CG iterations " +
                         validation::fmt("%.0f", static_cast<double>(tt.cg_iterations)) + ", E1(C) vs fully mixed " +
                         validation::fmt("%.1e", e1) + ", mass error " + validation::fmt("%.1e", mass_error),
                     "finite, C >= 0, mass 1e-12, minutes");
  EXPECT_EQ(tt.implicit_steps, sim.steps());
  EXPECT_LT(e1, 1e-3);  // fully mixed by 300 s
}

}  // namespace
