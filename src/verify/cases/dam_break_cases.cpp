// Dam breaks: 1-D Stoker (wet bed, with a D = 0 tracer) and Ritter (dry bed) at t = 50 s against
// the exact solutions, and the 2-D cylindrical dam break's radial symmetry.
#include <algorithm>
#include <cmath>
#include <numeric>

#include "case_support.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/verify/dam_break.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace sphflood::verify::detail {
namespace {

struct DamBreakRun {
  ErrorNorms h, u, c;  // depth, velocity (wet nodes) and tracer at the reference nodes
  double shock = 0.0;    // x where the depth first drops below (h_m + h_R) / 2, from the right
  double front = 0.0;    // last particle with d > 1 mm
  // Tracer C = 0.7 upstream, 0.5 downstream, D = 0: where the jump sits (midway between the
  // last 0.7 and the first 0.5 particle), and whether C kept exactly those two values, ordered.
  double contact = 0.0;
  bool two_values = true, ordered = true;
  double min_c = 1.0, max_c = 0.0;
  double mass_before = 0.0, mass_after = 0.0;
  std::size_t particles = 0;
  long steps = 0;
  double wall_s = 0.0;
};

// Flat frictionless channel [0, 2000] with walls at both ends, dam at 1000 m; spacing dx_left
// upstream and dx_right downstream (equal particle masses when h_l dx_l = h_r dx_r).
DamBreakRun run_dam_break(double h_left, double h_right, double dx_left, double dx_right) {
  const Stopwatch clock;
  particles::FluidParticles f;
  const double kappa = 1.2;
  // Masses calibrated so that the initial lattice has exactly the requested depths.
  const double s = kernels::lattice_sum<1>(kappa);
  for (double x = 0.5 * dx_left; x < 1000.0; x += dx_left)
    f.add(x, 0.0, kWaterDensity * h_left * dx_left / s, kWaterDensity * h_left, kappa * dx_left, 0.7);
  if (h_right > 0.0)
    for (double x = 1000.0 + 0.5 * dx_right; x < 2000.0; x += dx_right)
      f.add(x, 0.0, kWaterDensity * h_right * dx_right / s, kWaterDensity * h_right, kappa * dx_right, 0.5);
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.walls.x_min = 0.0;
  config.walls.x_max = 2000.0;
  config.cfl = 0.2;
  // The lattice-sum masses above already give the exact depths away from the dam; mass
  // calibration would try to keep the initial step sharp, which no kernel can (measured: E1(h)
  // 0.0056 with it, 0.0050 without, at 10 | 20 m).
  config.calibrate_masses = false;
  integrate::Simulation sim(std::move(f), config);
  DamBreakRun r;
  r.mass_before = sim.water_mass();
  sim.advance(50.0);
  r.mass_after = sim.water_mass();
  r.steps = sim.steps();
  r.particles = sim.fluid_count();

  // Particles sorted by x; depth, velocity and C linearly interpolated onto the reference
  // nodes x = 0, 1, ..., 2000 (the nodes of shared/reference/stoker_wet_t50.csv).
  const auto& p = sim.particles();
  std::vector<std::size_t> idx(sim.fluid_count());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](auto a, auto b) { return p.x[a] < p.x[b]; });
  std::vector<double> xs, ds, us, cs;
  double last_upstream = -1.0, first_downstream = -1.0;
  for (auto i : idx) {
    xs.push_back(p.x[i]);
    ds.push_back(p.depth[i]);
    us.push_back(p.u_full[i]);
    const double c = p.conc[i];
    cs.push_back(c);
    r.min_c = std::min(r.min_c, c);
    r.max_c = std::max(r.max_c, c);
    if (c != 0.7 && c != 0.5) r.two_values = false;
    if (c == 0.7) {
      if (first_downstream >= 0.0) r.ordered = false;
      last_upstream = p.x[i];
    } else if (first_downstream < 0.0) {
      first_downstream = p.x[i];
    }
  }
  r.contact = 0.5 * (last_upstream + first_downstream);
  std::vector<double> h_num(2001), u_num(2001), c_num(2001), h_ex(2001), u_ex(2001), c_ex(2001);
  const StokerDamBreak stoker({h_left, h_right > 0.0 ? h_right : 1.0, 1000.0});
  const RitterDamBreak ritter{h_left, 1000.0};
  for (int k = 0; k <= 2000; ++k) {
    const double x = k;
    // Between the walls and the outermost particles the profile is extended as a constant
    // (the water reaches the wall); beyond the last particle of a dry-bed run it is dry.
    const bool dry = h_right == 0.0 && x > xs.back();
    h_num[k] = dry ? 0.0 : interpolate_linear(xs, ds, x);
    u_num[k] = dry ? 0.0 : interpolate_linear(xs, us, x);
    c_num[k] = dry ? 0.0 : interpolate_linear(xs, cs, x);
    const auto st = h_right > 0 ? stoker.state(x, 50.0) : ritter.state(x, 50.0);
    h_ex[k] = st.h;
    u_ex[k] = st.u;
    c_ex[k] = h_right > 0 ? stoker.tracer(x, 50.0) : ritter.tracer(x, 50.0);
  }
  r.h = error_norms(h_num, h_ex);
  r.u = error_norms(u_num, u_ex, mask_above(h_ex, 0.0));
  r.c = error_norms(c_num, c_ex, mask_above(h_ex, 0.0));
  if (h_right > 0) {
    const double level = 0.5 * (stoker.h_middle() + h_right);
    for (std::size_t k = xs.size(); k-- > 1;)
      if (ds[k - 1] >= level && ds[k] < level) {
        r.shock = xs[k - 1] + (level - ds[k - 1]) / (ds[k] - ds[k - 1]) * (xs[k] - xs[k - 1]);
        break;
      }
  }
  for (std::size_t k = 0; k < xs.size(); ++k)
    if (ds[k] > 1e-3) r.front = xs[k];
  r.wall_s = clock.seconds();
  return r;
}

void fill_common(CaseRecord& rec, const DamBreakRun& r, const ErrorNorms& n) {
  rec.particles = r.particles;
  rec.steps = r.steps;
  rec.wall_s = r.wall_s;
  set_norms(rec, n);
  rec.mass_error = std::abs(r.mass_after - r.mass_before) / r.mass_before;
  rec.min_c = r.min_c;
  rec.max_c = r.max_c;
}

// Stoker h 10 | 5 m: spacing dx upstream and 2 dx downstream (equal particle masses).
CaseRecord stoker(double dx) {
  const DamBreakRun r = run_dam_break(10.0, 5.0, dx, 2 * dx);
  CaseRecord rec = make_record("stoker-1d", 1, "h at the 1 m reference nodes", dx);
  fill_common(rec, r, r.h);
  rec.metrics = {{"e1_u", r.u.e1}, {"bore_m", r.shock}, {"bore_exact_m", 1467.69}};
  Checks c(rec);
  c.equal("water mass change", rec.mass_error, 0.0);  // fixed particle masses, nothing leaves
  c.near("bore (m)", r.shock, 1467.69, 2 * 2 * dx);    // two downstream spacings
  // Targets: E1(h) <= 0.006 at 10 | 20 m, E1(h) <= 0.003 at 2.5 | 5 m (PySPH's SPH-SWE: 0.0089,
  // 0.0066, plateau 0.0044); measured 0.0050 and 0.0015.
  if (dx == 10.0) c.at_most("E1(h)", rec.e1, 0.006);
  if (dx <= 2.5) c.at_most("E1(h)", rec.e1, 0.003);
  c.finish();
  return rec;
}

// The same run's tracer (D = 0): carried unchanged, its jump on the contact x0 + u_m t.
CaseRecord stoker_tracer(double dx) {
  const DamBreakRun r = run_dam_break(10.0, 5.0, dx, 2 * dx);
  CaseRecord rec = make_record("stoker-tracer-1d", 1, "C at the 1 m reference nodes", dx);
  fill_common(rec, r, r.c);
  const double exact_contact = StokerDamBreak({10.0, 5.0, 1000.0}).contact_position(50.0);
  rec.metrics = {{"contact_m", r.contact}, {"contact_exact_m", exact_contact},
                 {"two_values", r.two_values ? 1.0 : 0.0}, {"ordered", r.ordered ? 1.0 : 0.0}};
  Checks c(rec);
  c.holds("C only 0.7 or 0.5", r.two_values);
  c.holds("C never reordered", r.ordered);
  c.near("C jump (m)", r.contact, exact_contact, 2 * dx);  // two upstream spacings
  c.finish();
  return rec;
}

// Ritter h 10 | 0 m.
CaseRecord ritter(double dx) {
  const DamBreakRun r = run_dam_break(10.0, 0.0, dx, dx);
  CaseRecord rec = make_record("ritter-1d", 1, "h at the 1 m reference nodes", dx);
  fill_common(rec, r, r.h);
  rec.min_c = rec.max_c = kNaN;  // dry bed: the tracer is 0.7 wherever wet, nothing to compare
  const double exact_front = RitterDamBreak{10.0, 1000.0}.front_position(50.0);
  rec.metrics = {{"e1_u", r.u.e1}, {"front_m", r.front}, {"front_exact_m", exact_front}};
  Checks c(rec);
  c.equal("water mass change", rec.mass_error, 0.0);
  if (dx <= 10.0) {
    c.at_most("E1(h)", rec.e1, 0.05);
    // Target: the front (last particle with d > 1 mm) within 3 % of 1990.45 m. Not met:
    // measured 1646 m (-17 %) at 10 m, 1716 m at 5 m, 1772 m at 2.5 m. The last particle
    // carries 1e5 kg of water while the exact solution holds only 6e4 kg beyond 1646 m, so
    // equal-mass particles cannot reach the thin tip; splitting (issue 6) is what moves the
    // front. The bound guards the measured value against regressions.
    c.above("front (m)", r.front, 1600.0);
  }
  c.finish();
  return rec;
}

// 10 m of water inside r < 30 m, 1 m outside, flat frictionless bed, walls at +-100 m, t = 4 s.
CaseRecord cylindrical(double dx) {
  const Stopwatch clock;
  const double half = 100.0;
  Setup setup = cylindrical_dam_break(half, 30.0, dx);
  integrate::Simulation sim(std::move(setup.particles), setup.config);
  const double mass0 = sim.water_mass();
  sim.advance(4.0);  // the bore reaches r ~ 65 m, well inside the walls

  // Mean depth in 8 angular sectors for radial bins of two spacings (4 m at the reference 2 m);
  // the symmetry measure is the largest spread (max - min over sectors) relative to the bin's
  // mean depth, over r < 80 m.
  constexpr int kSectors = 8;
  const double bin_width = 2.0 * dx;
  const int bins = static_cast<int>(80.0 / bin_width);
  std::vector<double> sum(bins * kSectors, 0.0), count(bins * kSectors, 0.0);
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    const int bin = static_cast<int>(std::hypot(p.x[i], p.y[i]) / bin_width);
    if (bin >= bins) continue;
    int sector = static_cast<int>((std::atan2(p.y[i], p.x[i]) + kPi) / (2 * kPi) * kSectors);
    sector = std::min(sector, kSectors - 1);
    sum[bin * kSectors + sector] += p.depth[i];
    count[bin * kSectors + sector] += 1;
  }
  double worst = 0.0;
  for (int b = 1; b < bins; ++b) {  // bin 0 holds too few particles per sector
    double lo = 1e30, hi = -1e30, mean = 0.0;
    for (int k = 0; k < kSectors; ++k) {
      const double m = sum[b * kSectors + k] / count[b * kSectors + k];
      lo = std::min(lo, m);
      hi = std::max(hi, m);
      mean += m / kSectors;
    }
    worst = std::max(worst, (hi - lo) / mean);
  }
  CaseRecord rec = make_record("cylindrical-dam-break-2d", 2, "none (symmetry measure in the metrics)", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  rec.mass_error = std::abs(sim.water_mass() - mass0) / mass0;
  rec.metrics = {{"sector_spread", worst}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_most("water mass change", rec.mass_error, 1e-12);
  // Measured 0.0083 at 2 m (the bore front, where the depth changes by a factor 2 within one
  // bin, dominates); 3 % leaves room for platform rounding, while a broken symmetry (a wall or
  // search bug) gives spreads of tens of percent.
  if (dx <= 2.0) c.below("largest angular spread of the sector-mean depth", worst, 0.03);
  c.finish();
  return rec;
}

}  // namespace

void add_dam_break_cases(std::vector<CaseInfo>& out) {
  out.push_back({"stoker-1d", "Stoker wet dam break (h 10|5 m, t 50 s; spacing upstream, twice downstream)", 1,
                 {20.0, 10.0, 5.0, 2.5, 1.25}, 3, true, stoker});
  out.push_back({"stoker-tracer-1d", "Stoker dam break's tracer (C 0.7|0.5, D 0, t 50 s)", 1,
                 {20.0, 10.0, 5.0, 2.5, 1.25}, 3, false, stoker_tracer});
  out.push_back({"ritter-1d", "Ritter dry dam break (h 10|0 m, t 50 s)", 1, {40.0, 20.0, 10.0, 5.0, 2.5}, 2, false,
                 ritter});
  out.push_back({"cylindrical-dam-break-2d", "cylindrical dam break (10|1 m, r 30 m, t 4 s)", 2, {8.0, 4.0, 2.0, 1.0},
                 2, false, cylindrical});
}

}  // namespace sphflood::verify::detail
