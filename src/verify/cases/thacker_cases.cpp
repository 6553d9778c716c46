// Thacker's planar surface oscillating in a paraboloid (2-D, frictionless, wet/dry), one period.
#include <algorithm>
#include <cmath>

#include "case_support.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/verify/error_norms.hpp"
#include "sphflood/verify/thacker.hpp"

namespace sphflood::verify::detail {
namespace {

// SWASHES case a = 1, h0 = 0.1, L = 4, eta = 0.5; bed and fluid at the spacing dx (a / dx
// particles per radius), run for one period.
CaseRecord thacker(double dx) {
  const Stopwatch clock;
  const ThackerPlanar exact;
  const terrain::Dem dem = thacker_dem(exact, dx);
  const terrain::BedParticles bed(dem, terrain::Roughness{0.0, {}, "none"});
  const terrain::BedSampler sampler(bed);
  particles::FluidParticles f = thacker_particles(exact, dem, dx);
  integrate::SimulationConfig config;
  config.swe.dim = 2;
  config.cfl = 0.2;
  integrate::Simulation sim(std::move(f), config, &sampler);
  const double mass_before = sim.water_mass();
  const double t_end = exact.period();
  // Half a period in, where the disc is farthest from its start: E1 on the particles.
  sim.advance(0.5 * t_end);
  double e1_half_particles = 0.0;
  {
    const auto& q = sim.particles();
    std::vector<double> dq, hq;
    for (std::size_t j = 0; j < sim.fluid_count(); ++j) {
      dq.push_back(q.depth[j]);
      hq.push_back(exact.depth(q.x[j], q.y[j], 0.5 * t_end));
    }
    e1_half_particles = error_norms(dq, hq).e1;
  }
  sim.advance(t_end);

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
        sum[a * nodes + b] +=
            p.mass[j] * kernels::CubicSpline2D::value(std::hypot(a * 0.04 - p.x[j], b * 0.04 - p.y[j]), h);
  }
  for (int a = 0; a < nodes; ++a)
    for (int b = 0; b < nodes; ++b) {
      num.push_back(sum[a * nodes + b] / kWaterDensity);
      ex.push_back(exact.depth(a * 0.04, b * 0.04, t_end));
    }
  const ErrorNorms nodes_norms = error_norms(num, ex);
  std::vector<double> ni, ei;
  const Vec2 centre = exact.wet_centre(t_end);
  for (int a = 0; a < nodes; ++a)
    for (int b = 0; b < nodes; ++b)
      if ((Vec2(a * 0.04, b * 0.04) - centre).norm() < 0.8) {
        ni.push_back(num[a * nodes + b]);
        ei.push_back(ex[a * nodes + b]);
      }
  const double e1_inner = error_norms(ni, ei).e1;
  // The same norm on the particles themselves: sum |d_i - h(x_i)| / sum h(x_i).
  std::vector<double> dp, hp;
  for (std::size_t j = 0; j < sim.fluid_count(); ++j) {
    dp.push_back(p.depth[j]);
    hp.push_back(exact.depth(p.x[j], p.y[j], t_end));
  }
  const double e1_particles = error_norms(dp, hp).e1;
  // Wet-disc centre: mass-weighted centroid of the particles (the exact disc's centroid is its
  // centre because the depth is radially symmetric about it).
  double mx = 0, my = 0, m = 0;
  for (std::size_t j = 0; j < sim.fluid_count(); ++j) {
    mx += p.mass[j] * p.x[j];
    my += p.mass[j] * p.y[j];
    m += p.mass[j];
  }
  const double centre_error = (Vec2(mx / m, my / m) - centre).norm();

  CaseRecord rec = make_record("thacker-2d", 2, "h (SPH summation) at the 0.04 m reference nodes after one period", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, nodes_norms);
  rec.mass_error = std::abs(sim.water_mass() - mass_before) / mass_before;
  rec.metrics = {{"e1_inner_0.8a", e1_inner},
                 {"e1_particles", e1_particles},
                 {"e1_particles_half_period", e1_half_particles},
                 {"centre_error_m", centre_error}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  // Particle masses are fixed and none is removed; the sums differ only by the summation order
  // after reordering by cell.
  c.at_most("water mass change", rec.mass_error, 1e-12);
  // At a / dx = 60 (where SWE-SPHysics reaches E1(h) = 1.3e-3 on its own case) the same
  // measurement of the exact initial state already gives E1 = 0.00167 (the SPH summation depth
  // next to the shoreline), and after one period measured 0.00167. Coarser spacings widen that
  // shoreline floor, so the E1 target applies from 60 per radius on.
  if (dx <= 1.0 / 60.0 + 1e-12) c.at_most("E1(h)", rec.e1, 0.003);
  c.at_most("centre error (m)", centre_error, dx);
  c.finish();
  return rec;
}

}  // namespace

terrain::Dem thacker_dem(const ThackerPlanar& exact, double dx) {
  const int cells = static_cast<int>(std::lround(exact.length / dx));
  return terrain::Dem::from_function(cells, cells, dx, [&](double x, double y) { return exact.bed(x, y); });
}

particles::FluidParticles thacker_particles(const ThackerPlanar& exact, const terrain::Dem& dem, double dx) {
  particles::FluidParticles f;
  const double kappa = 1.2;
  const Vec2 v0 = exact.velocity(0.0);
  for (int row = 0; row < dem.height(); ++row)
    for (int col = 0; col < dem.width(); ++col) {
      const Vec2 p = dem.geo.cell_centre_local(col, row);
      const double d0 = exact.depth(p.x(), p.y(), 0.0);
      if (d0 <= 1e-4 * exact.h0) continue;
      f.add(p.x(), p.y(), kWaterDensity * d0 * dx * dx, kWaterDensity * d0, kappa * dx);
      f.u.back() = v0.x();
      f.v.back() = v0.y();
    }
  return f;
}

void add_thacker_cases(std::vector<CaseInfo>& out) {
  out.push_back({"thacker-2d", "Thacker planar oscillation (a 1 m, h0 0.1 m), one period", 2,
                 {1.0 / 15.0, 1.0 / 30.0, 1.0 / 60.0}, 2, false, thacker});
}

}  // namespace sphflood::verify::detail
