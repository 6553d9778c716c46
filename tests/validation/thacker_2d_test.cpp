// Validation: Thacker's planar surface oscillating in a paraboloid (2-D, frictionless, wet/dry).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/verify/error_norms.hpp"
#include "sphflood/verify/thacker.hpp"
#include "record.hpp"

namespace {

using namespace sphflood;

struct ThackerResult {
  double e1 = 0.0, e1_inner = 0.0, e1_particles = 0.0, e1_half_particles = 0.0, centre_error = 0.0, mass_before = 0.0, mass_after = 0.0, wall_s = 0.0;
  std::size_t particles = 0;
  long steps = 0;
};

// SWASHES case a = 1, h0 = 0.1, L = 4, eta = 0.5 at spacing a / n_per_radius for bed and fluid.
ThackerResult run_thacker(int n_per_radius, double periods) {
  const verify::ThackerPlanar exact;
  const double dx = exact.a / n_per_radius;
  const int cells = static_cast<int>(std::lround(exact.length / dx));
  const terrain::Dem dem = terrain::Dem::from_function(cells, cells, dx, [&](double x, double y) {
    return exact.bed(x, y);
  });
  const terrain::BedParticles bed(dem, terrain::Roughness{0.0, {}, "none"});
  const terrain::BedSampler sampler(bed);
  particles::FluidParticles f;
  const double kappa = 1.2;
  const Vec2 v0 = exact.velocity(0.0);
  for (int row = 0; row < cells; ++row)
    for (int col = 0; col < cells; ++col) {
      const Vec2 p = dem.geo.cell_centre_local(col, row);
      const double d0 = exact.depth(p.x(), p.y(), 0.0);
      if (d0 <= 1e-4 * exact.h0) continue;
      f.add(p.x(), p.y(), kWaterDensity * d0 * dx * dx, kWaterDensity * d0, kappa * dx);
      f.u.back() = v0.x();
      f.v.back() = v0.y();
    }
  integrate::SimulationConfig config;
  config.swe.dim = 2;
  config.cfl = 0.2;
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config, &sampler);
  ThackerResult r;
  r.mass_before = sim.water_mass();
  const double t_end = periods * exact.period();
  if (periods > 0.5) {
    // Half a period in, where the disc is farthest from its start: E1 on the particles.
    sim.advance(0.5 * exact.period());
    const auto& q = sim.particles();
    std::vector<double> dq, hq;
    for (std::size_t j = 0; j < sim.fluid_count(); ++j) {
      dq.push_back(q.depth[j]);
      hq.push_back(exact.depth(q.x[j], q.y[j], 0.5 * exact.period()));
    }
    r.e1_half_particles = verify::error_norms(dq, hq).e1;
  }
  sim.advance(t_end);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.mass_after = sim.water_mass();
  r.particles = sim.fluid_count();
  r.steps = sim.steps();

  // Depth at the reference nodes (0.04 m spacing on [0, 4]^2) as the SPH summation
  // d(p) = sum_j m_j W(|p - x_j|, h_j) / rho_w, which falls to zero at the shoreline.
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  const int nodes = 101;
  std::vector<double> sum(nodes * nodes, 0.0);
  for (std::size_t j = 0; j < sim.fluid_count(); ++j) {
    const double h = p.h[j];
    const int c0 = std::max(0, static_cast<int>(std::ceil((p.x[j] - 2 * h) / 0.04)));
    const int c1 = std::min(nodes - 1, static_cast<int>(std::floor((p.x[j] + 2 * h) / 0.04)));
    const int r0 = std::max(0, static_cast<int>(std::ceil((p.y[j] - 2 * h) / 0.04)));
    const int r1 = std::min(nodes - 1, static_cast<int>(std::floor((p.y[j] + 2 * h) / 0.04)));
    for (int a = c0; a <= c1; ++a)
      for (int b = r0; b <= r1; ++b)
        sum[a * nodes + b] += p.mass[j] * kernels::CubicSpline2D::value(std::hypot(a * 0.04 - p.x[j], b * 0.04 - p.y[j]), h);
  }
  for (int a = 0; a < nodes; ++a)
    for (int b = 0; b < nodes; ++b) {
      num.push_back(sum[a * nodes + b] / kWaterDensity);
      ex.push_back(exact.depth(a * 0.04, b * 0.04, t_end));
    }
  r.e1 = verify::error_norms(num, ex).e1;
  std::vector<double> ni, ei;
  const Vec2 c = exact.wet_centre(t_end);
  for (int a = 0; a < nodes; ++a)
    for (int b = 0; b < nodes; ++b)
      if ((Vec2(a * 0.04, b * 0.04) - c).norm() < 0.8) {
        ni.push_back(num[a * nodes + b]);
        ei.push_back(ex[a * nodes + b]);
      }
  r.e1_inner = verify::error_norms(ni, ei).e1;
  // The same norm on the particles themselves: sum |d_i - h(x_i)| / sum h(x_i).
  std::vector<double> dp, hp;
  for (std::size_t j = 0; j < sim.fluid_count(); ++j) {
    dp.push_back(p.depth[j]);
    hp.push_back(exact.depth(p.x[j], p.y[j], t_end));
  }
  r.e1_particles = verify::error_norms(dp, hp).e1;
  // Wet-disc centre: mass-weighted centroid of the particles (the exact disc's centroid is its
  // centre because the depth is radially symmetric about it).
  double mx = 0, my = 0, m = 0;
  for (std::size_t j = 0; j < sim.fluid_count(); ++j) {
    mx += p.mass[j] * p.x[j];
    my += p.mass[j] * p.y[j];
    m += p.mass[j];
  }
  r.centre_error = (Vec2(mx / m, my / m) - exact.wet_centre(t_end)).norm();
  return r;
}

TEST(Thacker, PlanarSurfaceAfterOnePeriod) {
  // a / dx = 60, the resolution at which SWE-SPHysics reaches E1(h) = 1.3e-3 after one period.
  const ThackerResult r = run_thacker(60, 1.0);
  std::printf("thacker a/dx 60, one period: E1(h) %.5f (r < 0.8 a: %.5f, on particles %.5f), centre error %.4f m, %zu particles, %ld steps, %.1f s\n",
              r.e1, r.e1_inner, r.e1_particles, r.centre_error, r.particles, r.steps, r.wall_s);
  std::printf("  E1 on particles at T/2: %.5f\n", r.e1_half_particles);
  // The same measurement on the initial state gives E1 = 0.00167 (the SPH summation depth at
  // the nodes next to the shoreline), so the run adds almost nothing: measured 0.00167. On the
  // particles themselves E1 is 1e-5 at T/2 and at T (SWE-SPHysics: 1.3e-3 on its own case).
  validation::record("Thacker planar oscillation (a 1 m, h0 0.1 m), one period", 2, 1.0 / 60.0, r.particles,
                  r.steps, r.wall_s,
                  "E1(h) " + validation::fmt("%.5f", r.e1) + " on the nodes (initial-state floor 0.00167), " +
                      validation::fmt("%.1e", r.e1_particles) + " on the particles (" +
                      validation::fmt("%.1e", r.e1_half_particles) + " at T/2), centre error " +
                      validation::fmt("%.4f", r.centre_error) + " m",
                  "E1(h) <= 0.003, centre within one spacing");
  // Particle masses are fixed and none is removed; the sums differ only by the summation order
  // after reordering by cell.
  EXPECT_NEAR(r.mass_after, r.mass_before, 1e-12 * r.mass_before);
  EXPECT_LE(r.e1, 0.003);
  EXPECT_LE(r.centre_error, 1.0 / 60.0);
}

}  // namespace
