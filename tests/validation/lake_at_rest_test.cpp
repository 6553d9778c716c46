// Validation: still water over the SWASHES bump (immersed and emerged) must stay at rest.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/bed_line.hpp"
#include "record.hpp"

namespace {

using namespace sphflood;

double bump(double x) { return std::max(0.0, 0.2 - 0.05 * (x - 10.0) * (x - 10.0)); }

struct RestResult {
  // Maxima over the third quarter (early) and the last quarter of the run. Velocities grow from
  // round-off (1e-15) by a weakly unstable mode until they reach the MUSCL no-jump threshold
  // of 1e-5 m/s (formulation §2.4: below it Pi_ij vanishes), where Lax-Friedrichs dissipation
  // holds them; measured in 2-D: 1e-14 at 50 s, 1.2e-5 from 80 s on. "Not growing" is
  // asserted on the last two quarters, allowing growth up to twice that threshold.
  double max_u_early = 0.0, max_u = 0.0;      // m/s
  double max_eta_early = 0.0, max_eta = 0.0;  // m, |eta - eta0| over the same quarters
  double wall_s = 0.0;
  std::size_t particles = 0;
  long steps = 0;
};

// Runs to t_end, taking every second the largest speed and the largest surface error (away
// from the shoreline particles, d > 1 cm) over the third and the last quarter of the run.
RestResult observe(integrate::Simulation& sim, double eta0, double t_end) {
  const auto start = std::chrono::steady_clock::now();
  RestResult r;
  for (double t = 1.0; t <= t_end + 1e-9; t += 1.0) {
    sim.advance(t);
    const auto& p = sim.particles();
    double mu = 0.0, me = 0.0;
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      mu = std::max(mu, std::hypot(p.u_full[i], p.v_full[i]));
      if (p.depth[i] > 0.01) me = std::max(me, std::abs(p.depth[i] + p.bed[i] - eta0));
    }
    if (t > 0.5 * t_end && t <= 0.75 * t_end) {
      r.max_u_early = std::max(r.max_u_early, mu);
      r.max_eta_early = std::max(r.max_eta_early, me);
    } else if (t > 0.75 * t_end) {
      r.max_u = std::max(r.max_u, mu);
      r.max_eta = std::max(r.max_eta, me);
    }
  }
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.particles = sim.fluid_count();
  r.steps = sim.steps();
  return r;
}

// 1-D channel [0, 25] with walls, bed particles and fluid particles at spacing dx.
RestResult run_lake(double eta0, double dx, double t_end) {
  std::vector<double> b;
  for (double x = 0.5 * dx; x < 25.0; x += dx) b.push_back(bump(x));
  const terrain::BedLine line(0.5 * dx, dx, b, {0.0});
  particles::FluidParticles f;
  const double kappa = 1.2, s = kernels::lattice_sum<1>(kappa);
  for (double x = 0.5 * dx; x < 25.0; x += dx) {
    const double d0 = eta0 - line.sample(x).elevation;
    if (d0 <= 1e-3) continue;  // the dry island of the emerged case
    f.add(x, 0.0, kWaterDensity * d0 * dx / s, kWaterDensity * d0, kappa * dx);
  }
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.walls.x_min = 0.0;
  config.walls.x_max = 25.0;
  integrate::Simulation sim(std::move(f), config, nullptr, &line);
  return observe(sim, eta0, t_end);
}

// The same bed extruded over y in [0, 1] m, walls on all four sides, bed and fluid at dx.
RestResult run_lake_2d(double eta0, double dx, double t_end) {
  const int nx = static_cast<int>(std::lround(25.0 / dx)), ny = static_cast<int>(std::lround(1.0 / dx));
  const terrain::Dem dem = terrain::Dem::from_function(nx, ny, dx, [](double x, double) { return bump(x); });
  const terrain::BedParticles bed(dem, terrain::Roughness{0.0, {}, "none"});
  const terrain::BedSampler sampler(bed);
  particles::FluidParticles f;
  const double kappa = 1.2;
  for (int row = 0; row < ny; ++row)
    for (int col = 0; col < nx; ++col) {
      const Vec2 p = dem.geo.cell_centre_local(col, row);
      const double d0 = eta0 - sampler.sample(p).elevation;
      if (d0 <= 1e-3) continue;
      f.add(p.x(), p.y(), kWaterDensity * d0 * dx * dx, kWaterDensity * d0, kappa * dx);
    }
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = 25.0;
  config.walls.y_max = 1.0;
  integrate::Simulation sim(std::move(f), config, &sampler);
  return observe(sim, eta0, t_end);
}

void report(const char* name, const RestResult& r, int dim, double dx) {
  validation::record(name, dim, dx, r.particles, r.steps, r.wall_s,
                  "max|u| " + validation::fmt("%.2e", r.max_u) + " m/s, max|eta - eta0| " +
                      validation::fmt("%.2e", r.max_eta) + " m (75-100 s)",
                  "both <= 1e-3, not growing");
  std::printf("%s: max|u| %.2e (50-75 s) %.2e (75-100 s) m/s, max|eta-eta0| %.2e / %.2e m, %zu particles, %ld steps, %.1f s\n",
              name, r.max_u_early, r.max_u, r.max_eta_early, r.max_eta, r.particles, r.steps, r.wall_s);
}

// Targets: max|u| <= 1e-3 m/s and max|eta - eta0| <= 1e-3 m over the last quarter, and not
// growing: the last quarter no worse than 1.5 x the third quarter plus twice the MUSCL
// no-jump threshold (the level at which the round-off mode saturates, see RestResult).
void expect_at_rest(const RestResult& r) {
  EXPECT_LE(r.max_u, 1e-3);
  EXPECT_LE(r.max_eta, 1e-3);
  EXPECT_LE(r.max_u, 1.5 * r.max_u_early + 2e-5);
}

TEST(LakeAtRest, ImmersedBump1D) {
  const RestResult r = run_lake(0.5, 0.05, 100.0);
  report("lake at rest, immersed bump, 100 s", r, 1, 0.05);
  expect_at_rest(r);
}

TEST(LakeAtRest, EmergedBump1D) {
  const RestResult r = run_lake(0.1, 0.05, 100.0);
  report("lake at rest, emerged bump, 100 s", r, 1, 0.05);
  expect_at_rest(r);
}

TEST(LakeAtRest, ImmersedBump2D) {
  const RestResult r = run_lake_2d(0.5, 0.125, 100.0);
  report("lake at rest, immersed bump extruded, 100 s", r, 2, 0.125);
  expect_at_rest(r);
}

TEST(LakeAtRest, EmergedBump2D) {
  const RestResult r = run_lake_2d(0.1, 0.125, 100.0);
  report("lake at rest, emerged bump extruded, 100 s", r, 2, 0.125);
  expect_at_rest(r);
}

}  // namespace
