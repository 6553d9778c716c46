// Adaptive resolution (particle splitting and merging, formulation §6): the Ritter front in a
// 2-D channel with and without splitting, a cylindrical dam break that splits, a lake at rest
// with split particles (zone over a bump, whole flat basin), and a pollutant disc carried
// through a refinement zone.
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "case_support.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"
#include "sphflood/verify/dam_break.hpp"
#include "sphflood/verify/disc_source_2d.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace sphflood::verify::detail {
namespace {

// ---------------------------------------------------------------------------------------------
// Ritter dry dam break [formulation §9.3] in a 2-D channel: 10 m of water on [0, 1000] m, dry
// beyond, walls at x = 0, 2000 m and y = 0, 100 m; flat frictionless bed; t = 50 s. The 1-D
// driver of dam_break_cases.cpp runs with swe.dim = 1 and has no splitting (2-D only), hence
// this one.
struct RitterChannelRun {
  ErrorNorms front;   // h on [1500, 2000] m (exact depth 1.09 m at 1500 m, 0 at 1990.45 m)
  ErrorNorms all;     // h on [0, 2000] m
  double tip = 0.0;   // largest x of a particle with d > 1 mm
  double mass_error = 0.0;
  long splits = 0, merges = 0;
  std::size_t particles = 0;
  long steps = 0;
};

RitterChannelRun run_ritter_channel(double dx, bool split) {
  const double width = 100.0, h_left = 10.0, t_end = 50.0;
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
  integrate::Simulation sim(std::move(f), config);
  RitterChannelRun r;
  const double mass0 = sim.water_mass();
  sim.advance(t_end);
  r.mass_error = std::abs(sim.water_mass() - mass0) / mass0;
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
    if (p.depth[i] > 1e-3) r.tip = std::max(r.tip, p.x[i]);
  }
  std::vector<double> xs, ds;
  for (const auto& [b, sums] : bins) {
    xs.push_back(sums.first / counts[b]);
    ds.push_back(sums.second / counts[b]);
  }
  const RitterDamBreak exact{h_left, 1000.0};
  std::vector<double> num_front, ex_front, num_all, ex_all;
  for (int k = 0; k <= 2000; ++k) {
    const double x = k;
    const double h = x > xs.back() ? 0.0 : interpolate_linear(xs, ds, x);
    const double he = exact.state(x, t_end).h;
    num_all.push_back(h);
    ex_all.push_back(he);
    if (x >= 1500.0) num_front.push_back(h), ex_front.push_back(he);
  }
  r.front = error_norms(num_front, ex_front);
  r.all = error_norms(num_all, ex_all);
  return r;
}

// Both runs at one spacing: the record's norms are the split run's near the front.
CaseRecord ritter_split(double dx) {
  const Stopwatch clock;
  const RitterChannelRun plain = run_ritter_channel(dx, false);
  const RitterChannelRun split = run_ritter_channel(dx, true);
  const double exact_tip = RitterDamBreak{10.0, 1000.0}.front_position(50.0);
  CaseRecord rec =
      make_record("ritter-2d-split", 2, "h on [1500, 2000] m with splitting (5 m bin means, 1 m nodes)", dx);
  rec.particles = split.particles;
  rec.steps = plain.steps + split.steps;  // the plain and the default split run
  set_norms(rec, split.front);
  rec.mass_error = std::max(plain.mass_error, split.mass_error);
  rec.metrics = {{"e1_front_plain", plain.front.e1},
                 {"e1_front_split", split.front.e1},
                 {"e1_all_plain", plain.all.e1},
                 {"e1_all_split", split.all.e1},
                 {"front_plain_m", plain.tip},
                 {"front_split_m", split.tip},
                 {"front_exact_m", exact_tip},
                 {"mass_error_plain", plain.mass_error},
                 {"mass_error_split", split.mass_error},
                 {"splits", static_cast<double>(split.splits)},
                 {"merges", static_cast<double>(split.merges)},
                 {"particles_plain", static_cast<double>(plain.particles)},
                 {"steps_plain", static_cast<double>(plain.steps)},
                 {"steps_split", static_cast<double>(split.steps)}};
  rec.wall_s = clock.seconds();
  // Targets of issue 6: splitting lowers E1(h) near the front and moves the front towards the
  // exact 1990.45 m, not beyond it by more than one spacing (10 m at the reference spacing).
  // Measured at 10 m: E1 near the front 0.173 with splitting, front 1765.6 m. With refine.pattern =
  // square4 (not run here: 5 times the steps of the hexagon run): E1 0.208, front 1909 m, 1118
  // steps against 211 (docs/decisions.md, 2026-12-24).
  Checks c(rec);
  c.at_most("water mass change without splitting", plain.mass_error, 1e-12);
  c.at_most("water mass change with splitting", split.mass_error, 1e-12);
  c.above("splits", static_cast<double>(split.splits), 0.0);
  c.below("E1(h) on [1500, 2000] m with splitting, against without", split.front.e1, plain.front.e1);
  c.above("front with splitting (m), against without", split.tip, plain.tip);
  c.below("front with splitting (m)", split.tip, exact_tip + dx);
  c.finish();
  return rec;
}

// ---------------------------------------------------------------------------------------------
// Cylindrical dam break that splits: 10 m of water inside r < 20 m, 1 m outside, flat
// frictionless bed, walls at +-60 m, t = 3 s (the bore reaches r ~ 45 m). The reservoir thins
// as it empties and splits (h_eq > 1.2 h0).
struct Symmetry {
  double sector_spread = 0.0;  // largest (max - min) / mean of the sector-mean depths over radial bins
  double front_spread = 0.0;   // (max - min) / mean over sectors of the bore radius
};

// 8 angular sectors, radial bins of one spacing (2 m at the reference; the case without
// splitting, cylindrical-dam-break-2d, uses two spacings) out to r_max.
Symmetry measure_symmetry(const integrate::Simulation& sim, double bin_width, double r_max) {
  constexpr int kSectors = 8;
  const int bins = static_cast<int>(r_max / bin_width);
  std::vector<double> sum(static_cast<std::size_t>(bins * kSectors), 0.0), count(sum.size(), 0.0);
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    const double r = std::hypot(p.x[i], p.y[i]);
    const int bin = static_cast<int>(r / bin_width);
    if (bin >= bins) continue;
    const int sector =
        std::min(static_cast<int>((std::atan2(p.y[i], p.x[i]) + kPi) / (2 * kPi) * kSectors), kSectors - 1);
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

CaseRecord cylindrical_split(double dx) {
  const Stopwatch clock;
  Setup setup = cylindrical_dam_break(60.0, 20.0, dx);
  setup.config.refinement.enabled = true;
  setup.config.refinement.factor = 1.2;
  integrate::Simulation sim(std::move(setup.particles), setup.config);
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
  const Symmetry sym = measure_symmetry(sim, dx, 56.0);
  const auto& totals = sim.refinement_totals();
  CaseRecord rec = make_record("cylindrical-split", 2, "none (symmetry measures in the metrics)", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  rec.mass_error = std::abs(sim.water_mass() - mass0) / mass0;
  rec.metrics = {{"sector_spread", sym.sector_spread},
                 {"bore_radius_spread", sym.front_spread},
                 {"momentum_ratio", worst_momentum},
                 {"splits", static_cast<double>(totals.splits)},
                 {"merges", static_cast<double>(totals.merges)}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.above("splits", static_cast<double>(totals.splits), 0.0);
  c.at_most("water mass change", rec.mass_error, 1e-12);
  // By symmetry the total momentum stays zero; splitting conserves it to round-off.
  c.below("|sum m v| / sum m |v| every 0.5 s", worst_momentum, 1e-10);
  // The spreads at 2 m leave room over their measured values for platform rounding, while a
  // broken symmetry gives tens of percent. Coarser bins of one spacing hold the bore within a
  // bin or two, so the spreads are bounded where they were calibrated.
  if (dx <= 2.0) {
    c.below("largest angular spread of the sector-mean depth", sym.sector_spread, 0.03);
    c.below("spread of the bore radius over the sectors", sym.front_spread, 0.1);
  }
  c.finish();
  return rec;
}

// ---------------------------------------------------------------------------------------------
// Lake at rest with split particles: a basin of lround(length / dx) x lround(width / dx) cells,
// eta = 0.5 m over the SWASHES bump b = max(0, 0.2 - 0.05 (x - 10)^2) or a flat bed, walls all
// round; a zone over x in [zone_x0, zone_x1] asks for h = dx < h0 = 1.2 dx (0.5 m < 0.6 m at
// the reference 0.5 m), so its particles split at the first step; 20 s.
struct LakeRun {
  double max_u = 0.0, max_eta = 0.0;  // over the whole run, sampled every second
  double max_u_end = 0.0;             // over the last 5 s (t = 16 ... 20 s)
  ErrorNorms depth;                   // d against eta0 - b on the particles at 20 s
  double mass_error = 0.0;
  long splits = 0;
  std::size_t cells = 0;  // initial particles
  std::size_t particles = 0;
  long steps = 0;
};

LakeRun run_split_lake(double dx, double length, double width, bool bump, double zone_x0, double zone_x1,
                       refine::SplitPattern pattern = refine::SplitPattern::kAuto) {
  const double eta0 = 0.5, t_end = 20.0;
  const int nx = static_cast<int>(std::lround(length / dx)), ny = static_cast<int>(std::lround(width / dx));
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
  config.swe.clumping_guard = 0.4;
  config.refinement.enabled = true;
  config.refinement.criterion = refine::SplitCriterion::kNone;
  config.refinement.pattern = pattern;
  const double y1 = ny * dx + 1.0;
  config.refinement.zones.push_back(
      {transport::Polygon{{Vec2(zone_x0, -1), Vec2(zone_x1, -1), Vec2(zone_x1, y1), Vec2(zone_x0, y1)}}, dx});
  integrate::Simulation sim(std::move(f), config, &sampler);
  LakeRun r;
  r.cells = static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny);
  const double mass0 = sim.water_mass();
  for (double t = 1.0; t <= t_end + 1e-9; t += 1.0) {
    sim.advance(t);
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      const double u = std::hypot(p.u_full[i], p.v_full[i]);
      r.max_u = std::max(r.max_u, u);
      if (t > t_end - 5.0) r.max_u_end = std::max(r.max_u_end, u);
      r.max_eta = std::max(r.max_eta, std::abs(p.depth[i] + p.bed[i] - eta0));
    }
  }
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.depth[i]);
    ex.push_back(eta0 - p.bed[i]);
  }
  r.depth = error_norms(num, ex);
  r.mass_error = std::abs(sim.water_mass() - mass0) / mass0;
  r.splits = sim.refinement_totals().splits;
  r.particles = sim.fluid_count();
  r.steps = sim.steps();
  return r;
}

CaseRecord lake_record(const std::string& name, const LakeRun& r, double dx, const Stopwatch& clock) {
  CaseRecord rec = make_record(name, 2, "d against eta0 - b on the particles at 20 s", dx);
  rec.particles = r.particles;
  rec.steps = r.steps;
  set_norms(rec, r.depth);
  rec.mass_error = r.mass_error;
  rec.metrics = {{"max_u_0_20s", r.max_u},
                 {"max_u_15_20s", r.max_u_end},
                 {"max_eta_error_0_20s", r.max_eta},
                 {"splits", static_cast<double>(r.splits)},
                 {"initial_particles", static_cast<double>(r.cells)}};
  rec.wall_s = clock.seconds();
  return rec;
}

// Targets of issue 28 at every spacing and over the whole run: max|u| <= 1e-3 m/s and
// max|eta - eta0| <= 1e-3 m. The pattern auto (squares in still water, then the density fit of
// refine/density_fit.hpp) measured max|u| over 0-20 s 5.1e-4 / 6.3e-4 / 2.6e-3 m/s and
// max|eta - eta0| 3.6e-4 / 4.0e-4 / 7.6e-4 m at 1.25 / 1 / 0.5 m; the hexagon of formulation §6.1
// (the default, in the metrics) 2.5e-2 / 1.4e-2 / 3.1e-3 m/s. At 0.5 m the fit stalls at a
// relative density error of 1.8e-3 spread over the whole basin (every unsplit h shrinks towards
// 0.45 m from 0.6 m: the nearly singular mean mode), which leaves the peak above the target.
// The history of what was tried before is in docs/decisions.md (2026-12-24, 2026-12-25).
CaseRecord lake_split_zone(double dx) {
  const Stopwatch clock;
  const LakeRun r = run_split_lake(dx, 25.0, 5.0, true, 8.0, 12.0);
  const LakeRun hexagon = run_split_lake(dx, 25.0, 5.0, true, 8.0, 12.0, refine::SplitPattern::kHexagon7);
  CaseRecord rec = lake_record("lake-at-rest-split", r, dx, clock);
  rec.metrics.insert(rec.metrics.end(), {{"max_u_0_20s_hexagon7", hexagon.max_u},
                                         {"max_eta_error_0_20s_hexagon7", hexagon.max_eta}});
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.above("splits", static_cast<double>(r.splits), 0.0);
  c.at_most("max|u| over 0-20 s (m/s)", r.max_u, 1e-3);
  c.at_most("max|eta - eta0| over 0-20 s (m)", r.max_eta, 1e-3);
  c.at_most("water mass change", r.mass_error, 1e-12);
  c.finish();
  return rec;
}

// A whole flat basin split at once (10 m x 3 m, every particle split, two thirds of them beside
// a wall). The pattern auto splits still water into squares, the lattice of half the spacing
// with every density sum unchanged: measured max|u| 1.6e-15 / 1.6e-15 / 2.3e-15 m/s and
// max|eta - eta0| 3.3e-16 m at 1.5 / 1 / 0.5 m, so the 1e-3 holds with round-off to
// spare (this flat bed takes the variational form, in which a uniform lattice is at rest; the
// fit does nothing here). The hexagon of formulation §6.1, the default (in the metrics), reaches
// 1.9e-2 m/s at 0.5 m.
CaseRecord lake_split_all(double dx) {
  const Stopwatch clock;
  const LakeRun r = run_split_lake(dx, 10.0, 3.0, false, -1.0, 26.0);
  const LakeRun hexagon = run_split_lake(dx, 10.0, 3.0, false, -1.0, 26.0, refine::SplitPattern::kHexagon7);
  CaseRecord rec = lake_record("lake-at-rest-split-all", r, dx, clock);
  rec.metrics.insert(rec.metrics.end(), {{"max_u_0_20s_hexagon7", hexagon.max_u},
                                         {"max_eta_error_0_20s_hexagon7", hexagon.max_eta},
                                         {"mass_error_hexagon7", hexagon.mass_error}});
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.equal("splits (every particle once)", static_cast<double>(r.splits), static_cast<double>(r.cells));
  c.at_most("max|u| over 0-20 s (m/s)", r.max_u, 1e-3);           // issue 28's target
  c.at_most("max|eta - eta0| over 0-20 s (m)", r.max_eta, 1e-3);  // issue 28's target
  c.at_most("water mass change", r.mass_error, 1e-12);
  c.equal("hexagon7 splits (every particle once)", static_cast<double>(hexagon.splits), static_cast<double>(r.cells));
  c.at_most("hexagon7: water mass change", hexagon.mass_error, 1e-12);
  c.finish();
  return rec;
}

// ---------------------------------------------------------------------------------------------
// A pollutant disc carried through a refinement zone: doubly periodic 120 m x 60 m box, depth
// 1 m, uniform u = 1 m/s, disc R 10 m at (25, 30) m with C = 1, isotropic D = 1 m^2/s; the zone
// 45 < x < 70 m asks for h = (2.9 / 3) dx < h0 = 1.2 dx (2.9 m < 3.6 m at the reference 3 m):
// particles split as they enter it and merge again (pairs) after they leave it. t = 60 s (the
// disc centre ends at x = 85 m). E1 compares C at the end with the exact disc [formulation
// §9.4] summed over the periodic images.
CaseRecord disc_refine_zone(double dx) {
  const Stopwatch clock;
  const double lx = 120.0, ly = 60.0, t_end = 60.0, D = 1.0;
  const Vec2 centre(25.0, 30.0);
  const double s = kernels::lattice_sum<2>(1.2);
  particles::FluidParticles f;
  for (double x = 0.5 * dx; x < lx; x += dx)
    for (double y = 0.5 * dx; y < ly; y += dx) {
      f.add(x, y, kWaterDensity * dx * dx / s, kWaterDensity, 1.2 * dx, (Vec2(x, y) - centre).norm() <= 10.0 ? 1.0 : 0.0);
      f.u.back() = 1.0;
    }
  integrate::SimulationConfig config;
  config.periodic.x = config.periodic.y = true;
  config.periodic.x_hi = lx;
  config.periodic.y_hi = ly;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  config.refinement.enabled = true;
  config.refinement.criterion = refine::SplitCriterion::kNone;
  config.refinement.merge = true;
  config.refinement.zones.push_back(
      {transport::Polygon{{Vec2(45, -10), Vec2(70, -10), Vec2(70, 70), Vec2(45, 70)}}, 2.9 / 3.0 * dx});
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
  DiscSource2D exact;
  exact.radius = 10.0;
  exact.centre = centre;
  exact.velocity = Vec2(1.0, 0.0);
  exact.d_long = exact.d_trans = D;
  const auto periodic_exact = [&](double x, double y) {
    double c = 0.0;
    for (int a = -1; a <= 1; ++a)
      for (int b = -1; b <= 1; ++b) c += exact.concentration(x + a * lx, y + b * ly, t_end);
    return c;
  };
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(periodic_exact(p.x[i], p.y[i]));
  }
  const ErrorNorms n = error_norms(num, ex);
  const auto& totals = sim.refinement_totals();
  const double water_error = std::abs(sim.water_mass() - water0) / water0;
  CaseRecord rec = make_record("disc-refine-zone", 2, "C on the particles at 60 s", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, n);
  rec.mass_error = worst_mass;
  rec.min_c = c_min;
  rec.max_c = c_max;
  rec.metrics = {{"water_mass_error", water_error},
                 {"splits", static_cast<double>(totals.splits)},
                 {"merges", static_cast<double>(totals.merges)},
                 {"most_particles", static_cast<double>(most)}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.above("splits", static_cast<double>(totals.splits), 0.0);
  c.above("merges", static_cast<double>(totals.merges), 0.0);
  c.at_most("pollutant mass drift over every step", worst_mass, 1e-12);  // issue 6
  c.at_least("min C over every step", c_min, 0.0);
  c.at_most("max C over every step", c_max, 1.0);
  c.at_most("water mass change", water_error, 1e-12);
  c.finish();
  return rec;
}

}  // namespace

void add_splitting_cases(std::vector<CaseInfo>& out) {
  // The channel is 100 m wide: spacings that divide it. At 50 m (two rows) nothing splits and
  // no water passes 1500 m by 50 s (measured: E1 near the front 1, front 1387 m either way).
  out.push_back({"ritter-2d-split", "Ritter dry dam break in a 2-D channel, with and without splitting (t 50 s)", 2,
                 {25.0, 20.0, 10.0, 5.0}, 2, false, ritter_split});
  out.push_back({"cylindrical-split", "cylindrical dam break with splitting (10|1 m, r 20 m, t 3 s)", 2,
                 {8.0, 4.0, 2.0, 1.0}, 2, false, cylindrical_split});
  // Spacings that divide the basin's 25 m x 5 m.
  out.push_back({"lake-at-rest-split", "lake at rest over the bump (eta 0.5 m), zone 8-12 m split, 20 s", 2,
                 {1.25, 1.0, 0.5, 0.25}, 2, false, lake_split_zone});
  out.push_back({"lake-at-rest-split-all", "lake at rest, flat 10 m x 3 m basin, every particle split, 20 s", 2,
                 {1.5, 1.0, 0.5, 0.25}, 2, false, lake_split_all});
  out.push_back({"disc-refine-zone", "pollutant disc R 10 m through a refinement zone (split, merge), D 1 m2/s, t 60 s",
                 2, {6.0, 4.0, 3.0, 1.5}, 2, false, disc_refine_zone});
}

}  // namespace sphflood::verify::detail
