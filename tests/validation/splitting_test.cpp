// Validation of particle splitting and merging [formulation §6]: the Ritter front with and
// without splitting, a cylindrical dam break that splits, a lake at rest with split particles,
// and a pollutant disc carried through a refinement zone.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"
#include "sphflood/verify/dam_break.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace {

using namespace sphflood;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// ---------------------------------------------------------------------------------------------
// Ritter dry dam break [formulation §9.3] in a 2-D channel: 10 m of water on [0, 1000] m, dry
// beyond, walls at x = 0, 2000 m and y = 0, W; flat frictionless bed; t = 50 s.
struct RitterResult {
  double e1_front = 0.0;  // E1(h) on [1500, 2000] m (exact depth 1.09 m at 1500 m, 0 at 1990.45 m)
  double e1_all = 0.0;    // E1(h) on [0, 2000] m
  double front = 0.0;     // largest x of a particle with d > 1 mm
  double mass0 = 0.0, mass = 0.0;
  long splits = 0, merges = 0;
  std::size_t particles = 0;
  long steps = 0;
  double wall_s = 0.0;
};

RitterResult run_ritter(bool split) {
  const double dx = 10.0, width = 100.0, h_left = 10.0;
  const double s = kernels::lattice_sum<2>(1.2);
  particles::FluidParticles f;
  for (double x = 0.5 * dx; x < 1000.0; x += dx)
    for (double y = 0.5 * dx; y < width; y += dx)
      f.add(x, y, kWaterDensity * h_left * dx * dx / s, kWaterDensity * h_left, 1.2 * dx, 0.7);
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = 2000.0;
  config.walls.y_max = width;
  config.calibrate_masses = false;  // as the 1-D Ritter case: the lattice sum gives the depths
  if (split) {
    config.refinement.enabled = true;
    config.refinement.criterion = refine::SplitCriterion::kRelative;
    config.refinement.factor = 1.5;
  }
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config);
  RitterResult r;
  r.mass0 = sim.water_mass();
  sim.advance(50.0);
  r.wall_s = seconds_since(start);
  r.mass = sim.water_mass();
  r.splits = sim.refinement_totals().splits;
  r.merges = sim.refinement_totals().merges;
  r.particles = sim.fluid_count();
  r.steps = sim.steps();
  // The channel is 1-D-like: the depth profile is the mean depth of the particles in 5 m bins
  // of x (all y), linear between the bins' mean positions, dry beyond the last particle.
  const auto& p = sim.particles();
  std::map<long, std::pair<double, double>> bins;  // bin -> (sum x, sum d), counts below
  std::map<long, int> counts;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    const long b = static_cast<long>(std::floor(p.x[i] / 5.0));
    bins[b].first += p.x[i];
    bins[b].second += p.depth[i];
    ++counts[b];
    if (p.depth[i] > 1e-3) r.front = std::max(r.front, p.x[i]);
  }
  std::vector<double> xs, ds;
  for (const auto& [b, sums] : bins) {
    xs.push_back(sums.first / counts[b]);
    ds.push_back(sums.second / counts[b]);
  }
  const verify::RitterDamBreak exact{h_left, 1000.0};
  std::vector<double> num_front, ex_front, num_all, ex_all;
  for (int k = 0; k <= 2000; ++k) {
    const double x = k;
    const double h = x > xs.back() ? 0.0 : verify::interpolate_linear(xs, ds, x);
    const double he = exact.state(x, 50.0).h;
    num_all.push_back(h);
    ex_all.push_back(he);
    if (x >= 1500.0) num_front.push_back(h), ex_front.push_back(he);
  }
  r.e1_front = verify::error_norms(num_front, ex_front).e1;
  r.e1_all = verify::error_norms(num_all, ex_all).e1;
  return r;
}

TEST(SplittingRitter, SplittingSharpensTheFrontAndMovesItTowardsTheExactOne) {
  const RitterResult plain = run_ritter(false);
  const RitterResult split = run_ritter(true);
  for (const auto* r : {&plain, &split}) {
    const char* label = r == &plain ? "without splitting" : "with splitting   ";
    std::printf("ritter 2-D channel dx 10 m %s: E1(h) [1500, 2000] m %.4f, E1(h) all %.4f, front %.1f m (exact 1990.5), "
                "%ld splits, %ld merges, %zu particles, %ld steps, %.1f s\n",
                label, r->e1_front, r->e1_all, r->front, r->splits, r->merges, r->particles, r->steps, r->wall_s);
    EXPECT_NEAR(r->mass, r->mass0, 1e-12 * r->mass0);
  }
  EXPECT_GT(split.splits, 0);
  EXPECT_LT(split.e1_front, plain.e1_front);
  EXPECT_GT(split.front, plain.front);
  EXPECT_LT(split.front, 1990.45 + 10.0);  // and not beyond the exact front
}

// ---------------------------------------------------------------------------------------------
// Cylindrical dam break that splits: 10 m of water inside r < 20 m, 1 m outside, flat
// frictionless bed, walls at +-60 m, dx 2 m, t = 3 s (the bore reaches r ~ 45 m). The
// reservoir thins as it empties and splits (h_eq > 1.2 h0).
struct Symmetry {
  double sector_spread = 0.0;  // largest (max - min) / mean of the sector-mean depths over radial bins
  double front_spread = 0.0;   // (max - min) / mean over sectors of the bore radius
};

Symmetry measure_symmetry(const integrate::Simulation& sim, double r_max) {
  // 8 angular sectors, radial bins of 2 m (the cylindrical case of dam_break_2d_test.cpp uses 4 m).
  constexpr int kSectors = 8;
  const double bin_width = 2.0;
  const int bins = static_cast<int>(r_max / bin_width);
  std::vector<double> sum(static_cast<std::size_t>(bins * kSectors), 0.0), count(sum.size(), 0.0);
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    const double r = std::hypot(p.x[i], p.y[i]);
    const int bin = static_cast<int>(r / bin_width);
    if (bin >= bins) continue;
    const int sector = std::min(static_cast<int>((std::atan2(p.y[i], p.x[i]) + kPi) / (2 * kPi) * kSectors), kSectors - 1);
    sum[static_cast<std::size_t>(bin * kSectors + sector)] += p.depth[i];
    count[static_cast<std::size_t>(bin * kSectors + sector)] += 1;
  }
  Symmetry s;
  std::vector<double> front(kSectors, 0.0);
  for (int b = 2; b < bins; ++b) {  // the inner bins hold too few particles per sector
    double lo = 1e30, hi = -1e30, mean = 0.0;
    for (int k = 0; k < kSectors; ++k) {
      const auto c = static_cast<std::size_t>(b * kSectors + k);
      const double m = count[c] > 0 ? sum[c] / count[c] : 0.0;
      lo = std::min(lo, m), hi = std::max(hi, m), mean += m / kSectors;
      // The bore: the outermost bin whose sector-mean depth exceeds 1.5 m (1 m ahead of it).
      if (m > 1.5) front[static_cast<std::size_t>(k)] = bin_width * (b + 1);
    }
    s.sector_spread = std::max(s.sector_spread, (hi - lo) / mean);
  }
  const auto [lo, hi] = std::minmax_element(front.begin(), front.end());
  double mean = 0.0;
  for (double f : front) mean += f / kSectors;
  s.front_spread = (*hi - *lo) / mean;
  return s;
}

TEST(SplittingCylindrical, KeepsRadialSymmetryMassAndMomentum) {
  const double dx = 2.0, half = 60.0, s = kernels::lattice_sum<2>(1.2);
  particles::FluidParticles f;
  for (double x = -half + 0.5 * dx; x < half; x += dx)
    for (double y = -half + 0.5 * dx; y < half; y += dx) {
      const double d = std::hypot(x, y) < 20.0 ? 10.0 : 1.0;
      f.add(x, y, kWaterDensity * d * dx * dx / s, kWaterDensity * d, 1.2 * dx);
    }
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = -half;
  config.walls.x_max = config.walls.y_max = half;
  config.calibrate_masses = false;
  config.refinement.enabled = true;
  config.refinement.factor = 1.2;
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config);
  const double mass0 = sim.water_mass();
  double worst_momentum = 0.0;  // |sum m v| / sum m |v|, every 0.5 s
  for (double t = 0.5; t <= 3.0 + 1e-9; t += 0.5) {
    sim.advance(t);
    const auto& p = sim.particles();
    double px = 0.0, py = 0.0, scale = 0.0;
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      px += p.mass[i] * p.u_full[i];
      py += p.mass[i] * p.v_full[i];
      scale += p.mass[i] * std::hypot(p.u_full[i], p.v_full[i]);
    }
    worst_momentum = std::max(worst_momentum, std::hypot(px, py) / scale);
  }
  const double wall_s = seconds_since(start);
  const Symmetry sym = measure_symmetry(sim, 56.0);
  const long splits = sim.refinement_totals().splits;
  std::printf("cylindrical dam break with splitting dx 2 m, t 3 s: sector spread %.4f, bore radius spread %.4f, "
              "|sum m v| / sum m|v| %.1e, mass error %.1e, %ld splits, %zu particles, %ld steps, %.1f s\n",
              sym.sector_spread, sym.front_spread, worst_momentum, std::abs(sim.water_mass() - mass0) / mass0, splits,
              sim.fluid_count(), sim.steps(), wall_s);
  EXPECT_GT(splits, 0);
  EXPECT_NEAR(sim.water_mass(), mass0, 1e-12 * mass0);
  EXPECT_LT(worst_momentum, 1e-10);
  EXPECT_LT(sym.sector_spread, 0.03);
  EXPECT_LT(sym.front_spread, 0.1);
}

// ---------------------------------------------------------------------------------------------
// Lake at rest with split particles: a basin of nx x ny cells of 0.5 m (25 m x 5 m with the
// bump), eta = 0.5 m over the SWASHES bump b = max(0, 0.2 - 0.05 (x - 10)^2) or a flat bed,
// walls all round; a zone asks for h 0.5 m < h0 = 0.6 m, so its particles split at the first
// step; 20 s.
struct LakeResult {
  double max_u = 0.0, max_eta = 0.0;  // over the whole run, sampled every second
  double max_u_end = 0.0;             // over the last 5 s
  long splits = 0;
};

LakeResult run_split_lake(int nx, int ny, bool bump, double zone_x0, double zone_x1, double clumping_guard,
                          const std::string& label) {
  const double dx = 0.5, eta0 = 0.5;
  const terrain::Dem dem = terrain::Dem::from_function(nx, ny, dx, [bump](double x, double) {
    return bump ? std::max(0.0, 0.2 - 0.05 * (x - 10.0) * (x - 10.0)) : 0.0;
  });
  const terrain::BedParticles bed(dem, terrain::Roughness{0.0, {}, "none"});
  const terrain::BedSampler sampler(bed);
  particles::FluidParticles f;
  for (int row = 0; row < ny; ++row)
    for (int col = 0; col < nx; ++col) {
      const Vec2 p = dem.geo.cell_centre_local(col, row);
      const double d0 = eta0 - sampler.sample(p).elevation;
      f.add(p.x(), p.y(), kWaterDensity * d0 * dx * dx, kWaterDensity * d0, 1.2 * dx);
    }
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = nx * dx;
  config.walls.y_max = ny * dx;
  config.swe.clumping_guard = clumping_guard;
  config.refinement.enabled = true;
  config.refinement.criterion = refine::SplitCriterion::kNone;
  config.refinement.zones.push_back(
      {transport::Polygon{{Vec2(zone_x0, -1), Vec2(zone_x1, -1), Vec2(zone_x1, 6), Vec2(zone_x0, 6)}}, 0.5});
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config, &sampler);
  LakeResult r;
  for (double t = 1.0; t <= 20.0 + 1e-9; t += 1.0) {
    sim.advance(t);
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      const double u = std::hypot(p.u_full[i], p.v_full[i]);
      r.max_u = std::max(r.max_u, u);
      if (t > 15.0) r.max_u_end = std::max(r.max_u_end, u);
      r.max_eta = std::max(r.max_eta, std::abs(p.depth[i] + p.bed[i] - eta0));
    }
  }
  const double wall_s = seconds_since(start);
  r.splits = sim.refinement_totals().splits;
  std::printf("lake at rest with split particles, %s: max|u| %.2e m/s (%.2e over 15-20 s), max|eta - eta0| %.2e m, "
              "%ld splits, %zu particles, %ld steps, %.1f s\n",
              label.c_str(), r.max_u, r.max_u_end, r.max_eta, r.splits, sim.fluid_count(), sim.steps(), wall_s);
  return r;
}

// Target max|u| <= 1e-3 m/s: met over the last 5 s, not yet at the peak of the first seconds.
// Measured on this basin, zone over the bump (max|u| over the run / over 15-20 s):
//   gather density, guard 0.4 (h_i + h_j)/2 ........... 7.9e-2 m/s, max|eta - eta0| 1.9e-2 m
//   scatter density (formulation §1.4, §6.1), same guard  7.9e-2 m/s, 1.8e-2 m
//   scatter density, guard on the spacing 1.2 sqrt(S V)   5.2e-2 / 7.4e-3 m/s, 9.7e-3 m
//   + coincident vertices join (refine::kCoincidence) .... 3.2e-3 / 6.2e-4 m/s, 2.7e-3 m (the solver now)
// On a square lattice facing vertices of neighbouring hexagons would land 0.033 h_parent apart,
// inside the clumping guard, which pushed them apart from rest; now such a vertex joins the
// particle it lands on, and one next to a mirror wall joins its centre. Tried and dropped
// (measured, not better): choosing each hexagon's rotation for the largest clearance (the lattice
// then loses its regularity: 1.2e-2 m/s), and redistributing the daughters' masses to reproduce the
// parent's surface (4.4e-3 m/s; the steps left sit at the zone's edge, in unsplit particles). The
// remaining peak (3.2e-3 m/s) is the edge of the zone, where split and unsplit particles meet.
// A whole flat basin split at once (10 m x 3 m, every particle split, two thirds of them beside
// a wall) stays at 1.9e-2 m/s with the clumping guard, as before joining; without the guard,
// 1.9e-2 m/s too (it was 5e-3 before joining, the wall joins now change the wall rows). The
// assertions guard the measured values against regressions.
TEST(SplittingLakeAtRest, SplitParticlesStayNearlyAtRest) {
  const LakeResult zone = run_split_lake(50, 10, true, 8.0, 12.0, 0.4, "25 x 5 m over the bump, zone 8-12 m");
  EXPECT_GT(zone.splits, 0);
  EXPECT_LE(zone.max_u, 4e-3);      // measured 3.15e-3
  EXPECT_LE(zone.max_u_end, 1e-3);  // the target; measured 6.2e-4
  EXPECT_LE(zone.max_eta, 3.5e-3);  // measured 2.65e-3
  const LakeResult all = run_split_lake(20, 6, false, -1.0, 26.0, 0.4, "10 x 3 m flat, all split");
  EXPECT_EQ(all.splits, 120);
  EXPECT_LE(all.max_u, 2.5e-2);  // measured 1.86e-2
}

// ---------------------------------------------------------------------------------------------
// A pollutant disc carried through a refinement zone: doubly periodic 120 m x 60 m box, depth
// 1 m, uniform u = 1 m/s, dx 3 m, disc R 10 m at (25, 30) m with C = 1, isotropic D = 1
// m^2/s; the zone 45 < x < 70 m asks for h 2.9 m < h0 = 3.6 m: particles split as they enter
// it and merge again (pairs) after they leave it. t = 60 s (the disc centre ends at x = 85 m).
TEST(SplittingPollutantDisc, CrossesARefinementZoneConservingMassAndPositivity) {
  const double dx = 3.0, lx = 120.0, ly = 60.0, t_end = 60.0;
  const double s = kernels::lattice_sum<2>(1.2);
  particles::FluidParticles f;
  for (double x = 0.5 * dx; x < lx; x += dx)
    for (double y = 0.5 * dx; y < ly; y += dx) {
      f.add(x, y, kWaterDensity * dx * dx / s, kWaterDensity, 1.2 * dx, std::hypot(x - 25.0, y - 30.0) <= 10.0 ? 1.0 : 0.0);
      f.u.back() = 1.0;
    }
  integrate::SimulationConfig config;
  config.periodic.x = config.periodic.y = true;
  config.periodic.x_hi = lx;
  config.periodic.y_hi = ly;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(1.0);
  config.refinement.enabled = true;
  config.refinement.criterion = refine::SplitCriterion::kNone;
  config.refinement.merge = true;
  config.refinement.zones.push_back({transport::Polygon{{Vec2(45, -10), Vec2(70, -10), Vec2(70, 70), Vec2(45, 70)}}, 2.9});
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config);
  const double m0 = sim.pollutant_mass(), water0 = sim.water_mass();
  double worst_mass = 0.0, c_min = 0.0, c_max = 0.0;
  std::size_t most = 0;
  while (sim.time() < t_end) {
    sim.advance_step(t_end);
    const auto& c = sim.particles().conc;
    const auto [lo, hi] = std::minmax_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(sim.fluid_count()));
    c_min = std::min(c_min, *lo);
    c_max = std::max(c_max, *hi);
    worst_mass = std::max(worst_mass, std::abs(sim.pollutant_mass() - sim.transport_totals().clamp_mass - m0) / m0);
    most = std::max(most, sim.fluid_count());
  }
  const double wall_s = seconds_since(start);
  const auto& t = sim.refinement_totals();
  std::printf("pollutant disc through a refinement zone: worst pollutant mass error %.1e, min C %.2e, max C %.4f, "
              "water mass error %.1e, %ld splits, %ld merges, up to %zu particles (%zu at the end), %ld steps, %.1f s\n",
              worst_mass, c_min, c_max, std::abs(sim.water_mass() - water0) / water0, t.splits, t.merges, most,
              sim.fluid_count(), sim.steps(), wall_s);
  EXPECT_GT(t.splits, 0);
  EXPECT_GT(t.merges, 0);
  EXPECT_LE(worst_mass, 1e-12);
  EXPECT_GE(c_min, 0.0);
  EXPECT_LE(c_max, 1.0);
  EXPECT_NEAR(sim.water_mass(), water0, 1e-12 * water0);
}

}  // namespace
