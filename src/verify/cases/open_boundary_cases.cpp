// Open boundaries (inflow/outflow buffer zones, formulation §4.2) in 1-D: uniform flow through
// a channel, the subcritical inflow invariant against the original code's, and the inflow
// source of pollutant against Ogata-Banks.
#include <algorithm>
#include <cmath>

#include "case_support.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/verify/advection_diffusion_1d.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace sphflood::verify::detail {
namespace {

using boundaries::OpenBoundary;
using boundaries::OpenBoundaryKind;
using boundaries::TimeSeries;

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

// The seed's §3.1 channel (u = 2 m/s, d = 1 m, Fr = 0.64) on a 1 km domain instead of 10 km
// (CI time): after 2600 s (five transits) depth and velocity stay within 0.5 %.
CaseRecord uniform_channel(double dx) {
  const Stopwatch clock;
  const double L = 1000.0, d = 1.0, u = 2.0, t_end = 2600.0;
  integrate::Simulation sim(lattice(L, dx, d, u), channel_config(L, d, u, dx));
  const double m0 = sim.water_mass();
  double worst_d = 0.0, worst_u = 0.0;
  while (sim.time() < t_end) {
    sim.advance_step(t_end);
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      worst_d = std::max(worst_d, std::abs(p.depth[i] - d) / d);
      worst_u = std::max(worst_u, std::abs(p.u_full[i] - u) / u);
    }
    if (!(worst_d < 0.05)) break;  // far off already: stop, the check below reports it
  }
  const auto& zin = sim.open_boundaries()[0].ledger();
  const auto& zout = sim.open_boundaries()[1].ledger();
  const double net = (zin.volume_in - zin.volume_out + zout.volume_in - zout.volume_out) * kWaterDensity;
  const double balance = std::abs(sim.water_mass() - m0 - net) / m0;
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) num.push_back(p.depth[i]), ex.push_back(d);
  const ErrorNorms n = error_norms(num, ex);
  CaseRecord rec = make_record("open-channel-1d", 1, "d on the particles at 2600 s against 1 m", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, n);
  rec.mass_error = balance;
  const double pollutant_residual = sim.pollutant_balance().relative_residual();
  rec.metrics = {{"max_rel_depth_error", worst_d},
                 {"max_rel_velocity_error", worst_u},
                 {"particles_in", static_cast<double>(zin.particles_in)},
                 {"particles_out", static_cast<double>(zout.particles_out)},
                 {"subcritical_inflow", zin.regime == boundaries::FlowRegime::kSubcritical ? 1.0 : 0.0},
                 {"pollutant_balance_residual", pollutant_residual}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.below("max |d - 1| / 1 over every step (stops the run)", worst_d, 0.05);
  c.at_most("max |d - 1| / 1 over every step", worst_d, 5e-3);  // issue 5
  c.at_most("max |u - 2| / 2 over every step", worst_u, 5e-3);
  c.at_most("water volume balance with the boundary terms", balance, 1e-9);
  c.holds("inflow regime subcritical", zin.regime == boundaries::FlowRegime::kSubcritical);
  c.near("particles in through the inflow", static_cast<double>(zin.particles_in), u * t_end / dx, 2.0);
  // The inflow carries C = 1 (D = 0): the pollutant balance closes through the boundary terms.
  c.at_most("|pollutant balance residual|", std::abs(pollutant_residual), 1e-12);
  c.finish();
  return rec;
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
  double mass_error = 0.0;   // water balance with the boundary terms
  long steps = 0;
  std::size_t n = 0;
};

PistonResult piston(boundaries::SubcriticalInvariant invariant, double d1, double dx) {
  const double L = 400.0, d0 = 1.0, u_p = 0.5;
  auto config = channel_config(L, d0, u_p, dx);
  config.open_boundaries[0].depth.reset();  // only the velocity is imposed
  config.open_boundary_invariant = invariant;
  integrate::Simulation sim(lattice(L, dx, d0, 0.0), config);
  const double m0 = sim.water_mass();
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
  const auto& zin = sim.open_boundaries()[0].ledger();
  const auto& zout = sim.open_boundaries()[1].ledger();
  const double net = (zin.volume_in - zin.volume_out + zout.volume_in - zout.volume_out) * kWaterDensity;
  r.mass_error = std::abs(sim.water_mass() - m0 - net) / m0;
  r.steps = sim.steps();
  r.n = sim.fluid_count();
  return r;
}

CaseRecord piston_inflow(double dx) {
  const Stopwatch clock;
  const double d1 = bore_depth(1.0, 0.5);
  const PistonResult right = piston(boundaries::SubcriticalInvariant::kCharacteristic, d1, dx);
  const PistonResult wrong = piston(boundaries::SubcriticalInvariant::kOriginalCode, d1, dx);
  const double e_right = std::abs(right.behind - d1) / d1, e_wrong = std::abs(wrong.behind - d1) / d1;
  CaseRecord rec = make_record("piston-inflow-1d", 1, "mean d on 10-60 m at 40 s against the bore state d1", dx);
  rec.particles = right.n;
  rec.steps = right.steps + wrong.steps;  // both runs
  // One sample: the three relative norms coincide.
  rec.e1 = rec.e2 = rec.einf = e_right;
  rec.mass_error = right.mass_error;
  rec.metrics = {{"bore_depth_exact_m", d1},
                 {"early_boundary_error_correct", right.worst_early},
                 {"early_boundary_error_original", wrong.worst_early},
                 {"behind_bore_error_correct", e_right},
                 {"behind_bore_error_original", e_wrong}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_most("water volume balance with the boundary terms", right.mass_error, 1e-9);
  // At 1 m the correct form's early error is 4.7 % (at the rear layer while the water next to
  // the line is still accelerating) against 22 % for the original sign; other spacings put the
  // rear layer elsewhere, so those two bounds are for 1 m and finer.
  if (dx <= 1.0) {
    c.at_most("early boundary depth error, correct invariant", right.worst_early, 0.06);
    c.at_least("early boundary depth error, original invariant", wrong.worst_early, 0.15);
  }
  c.at_most("depth error behind the bore, correct invariant", e_right, 0.01);
  c.at_most("depth error behind the bore, original invariant", e_wrong, 0.01);  // transient leaves no trace
  c.finish();
  return rec;
}

// A stream reflected by a wall: a channel [0, L] full of the supercritical stream (d1, u1),
// Fr1 = 2, fed by an inflow imposing it at x = 0, ends in a wall at x = L. A bore runs back from
// the wall and leaves still water of depth d2 = r d1 behind it; mass and momentum across the
// bore (moving at -w) give d1 (u1 + w) = d2 w and 2 r Fr1^2 = (r - 1)^2 (r + 1), so r = 3.5 and
// w = u1 / (r - 1). The still water stands above the stream's energy head E1 = d1 + u1^2 / 2g
// (d2 / E1 = 1.17; up to 1.45 near Fr1 = 0.9): where a jet is stopped by a bank, the
// shallow-water equations raise the surface above the head of the water that feeds it, so a
// level above the reservoir's below a breach is not by itself a numerical error.
double reflected_bore_ratio(double froude) {
  double lo = 1.0, hi = 2.0 + 2.0 * froude * froude;  // the cubic changes sign on (lo, hi)
  for (int it = 0; it < 200; ++it) {
    const double r = 0.5 * (lo + hi);
    ((r - 1.0) * (r - 1.0) * (r + 1.0) < 2.0 * r * froude * froude ? lo : hi) = r;
  }
  return 0.5 * (lo + hi);
}

CaseRecord reflected_bore(double dx) {
  const Stopwatch clock;
  const double L = 400.0, d1 = 1.0, froude = 2.0, t_end = 100.0;
  const double u1 = froude * std::sqrt(kGravity * d1), r = reflected_bore_ratio(froude);
  const double d2 = r * d1, w = u1 / (r - 1.0), e1 = d1 + u1 * u1 / (2.0 * kGravity);
  auto config = channel_config(L, d1, u1, dx);
  config.open_boundaries.pop_back();  // no outflow: a wall at x = L
  config.walls.x_max = L;
  integrate::Simulation sim(lattice(L, dx, d1, u1), config);
  const double m0 = sim.water_mass();
  double highest = 0.0;  // the largest particle depth over the run
  while (sim.time() < t_end) {
    sim.advance_step(t_end);
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) highest = std::max(highest, sim.particles().depth[i]);
  }
  const double x_bore = L - w * t_end;  // 150 m: the inflow at 0 has not been reached
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  double behind = 0.0, ahead = 0.0;
  int n_behind = 0, n_ahead = 0;
  double crossing = L;  // the bore's position: the last particle from the wall with d >= (d1 + d2) / 2
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    const double x = p.x[i];
    num.push_back(p.depth[i]);
    ex.push_back(x < x_bore ? d1 : d2);
    if (x > x_bore + 20.0 && x < L - 20.0) behind += p.depth[i], ++n_behind;
    if (x > 20.0 && x < x_bore - 20.0) ahead += p.depth[i], ++n_ahead;
    if (p.depth[i] >= 0.5 * (d1 + d2)) crossing = std::min(crossing, x);
  }
  behind /= n_behind;
  ahead /= n_ahead;
  const ErrorNorms n = error_norms(num, ex);
  const auto& zin = sim.open_boundaries()[0].ledger();
  const double net = (zin.volume_in - zin.volume_out) * kWaterDensity;
  CaseRecord rec = make_record("reflected-bore-1d", 1, "d on the particles at 100 s against the reflected bore", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, n);
  rec.mass_error = std::abs(sim.water_mass() - m0 - net) / m0;
  rec.metrics = {{"d2_exact_m", d2},
                 {"energy_head_e1_m", e1},
                 {"d2_over_e1", d2 / e1},
                 {"mean_depth_behind_m", behind},
                 {"mean_depth_ahead_m", ahead},
                 {"highest_particle_depth_m", highest},
                 {"bore_position_m", crossing},
                 {"bore_position_exact_m", x_bore}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_most("water volume balance with the boundary terms", rec.mass_error, 1e-9);
  c.at_most("|mean depth behind the bore - d2| / d2", std::abs(behind - d2) / d2, 0.01);
  c.at_most("|mean depth ahead of the bore - d1| / d1", std::abs(ahead - d1) / d1, 0.01);
  // Measured at 4, 2 and 1 m: the bore lags the exact position by 1.3, 0.95, 0.50 m; the mean depths
  // within 0.1 %; the deepest particle 1.1 % above d2 (the bore's overshoot).
  c.at_most("|bore position - exact| (m)", std::abs(crossing - x_bore), 3.0 * dx);
  c.at_most("highest particle depth over d2", highest / d2, 1.02);
  // The physics the case is for: the water behind the bore stands above the stream's head.
  c.at_least("mean depth behind the bore over E1", behind / e1, 1.1);
  c.finish();
  return rec;
}

// Formulation §9.2: the time-continuous inflow source (C = 1 carried in from t = 0) against
// Ogata-Banks, D = 5 m^2/s at t = 1300 s, on a 3.2 km channel (the front is at 2.6 km).
// The buffers carry no diffusive flux (row_source -1): C enters by advection only.
CaseRecord ogata_banks_at(const char* name, double D, double t, double L, double dx) {
  const Stopwatch clock;
  auto config = channel_config(L, 1.0, 2.0, dx);
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  integrate::Simulation sim(lattice(L, dx, 1.0, 2.0), config);
  sim.advance(t);
  const OgataBanks1D exact{1.0, 2.0, D};
  std::vector<double> num, ex;
  double min_c = 1e300, max_c = -1e300;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(sim.particles().conc[i]);
    ex.push_back(exact.concentration(sim.particles().x[i], t));
    min_c = std::min(min_c, num.back());
    max_c = std::max(max_c, num.back());
  }
  const ErrorNorms n = error_norms(num, ex);
  CaseRecord rec = make_record(name, 1, "C on the particles at " + detail::num(t) + " s", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, n);
  rec.mass_error = std::abs(sim.pollutant_balance().relative_residual());
  rec.min_c = min_c;
  rec.max_c = max_c;
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_most("E1(C)", n.e1, 0.02);  // issue 5; measured 9.6e-4 at 1 m (D 5, 1300 s)
  c.at_most("|pollutant balance residual| with the boundary terms", rec.mass_error, 1e-10);
  c.finish();
  return rec;
}

// Issue 5: the seed's 1-D box source [formulation §9.1] with the real set-up - inflow (C = 0) at
// x = 0 and outflow at x = 8 km instead of a periodic domain: u = 2 m/s, d = 1 m, C = 1 on
// [1000, 2000] m, against the free-space erf solution at 1300 and 2600 s (the box is then at
// [6200, 7200] m, 800 m from the outflow). C stays in [0, 1] at every step and the pollutant
// balance closes through the boundary terms; with D = 0 no diffusion work is done and every
// particle keeps C exactly 0 or 1.
CaseRecord box_open_at(const char* name, double D, double dx) {
  const Stopwatch clock;
  const double L = 8000.0, a = 1000.0, b = 2000.0, u = 2.0;
  auto config = channel_config(L, 1.0, u, dx);
  config.open_boundaries[0].concentration = TimeSeries::constant(0.0);
  config.diffusivity = D > 0.0 ? transport::DiffusivityParameters::isotropic_constant(D) : transport::DiffusivityParameters{};
  particles::FluidParticles f = lattice(L, dx, 1.0, u);
  for (std::size_t i = 0; i < f.size(); ++i) f.conc[i] = f.x[i] >= a && f.x[i] <= b ? 1.0 : 0.0;
  integrate::Simulation sim(std::move(f), config);
  const BoxSource1D exact{a, b, 1.0, u, D};
  double min_c = 1e300, max_c = -1e300, worst_balance = 0.0;
  bool exact_values = true;
  std::vector<ErrorNorms> norms;
  for (double t : {1300.0, 2600.0}) {
    while (sim.time() < t) {
      sim.advance_step(t);
      const auto& c = sim.particles().conc;
      for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
        min_c = std::min(min_c, c[i]);
        max_c = std::max(max_c, c[i]);
        exact_values = exact_values && (c[i] == 0.0 || c[i] == 1.0);
      }
      worst_balance = std::max(worst_balance, std::abs(sim.pollutant_balance().relative_residual()));
    }
    std::vector<double> num, ex;
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      num.push_back(sim.particles().conc[i]);
      ex.push_back(exact.concentration(sim.particles().x[i], t));
    }
    norms.push_back(error_norms(num, ex));
  }
  CaseRecord rec = make_record(name, 1, "C on the particles at 1300 s", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, norms[0]);
  rec.mass_error = worst_balance;
  rec.min_c = min_c;
  rec.max_c = max_c;
  rec.metrics = {{"e1_t2600", norms[1].e1},
                 {"diffusion_calls", static_cast<double>(sim.transport_totals().calls)},
                 {"c_exactly_0_or_1", exact_values ? 1.0 : 0.0}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_least("min C over every step", min_c, 0.0);
  c.at_most("max C over every step", max_c, 1.0);
  c.at_most("|pollutant balance residual| with the boundary terms, every step", worst_balance, 1e-10);
  if (D == 0.0) {
    c.equal("flow steps with diffusion work", static_cast<double>(sim.transport_totals().calls), 0.0);
    c.holds("every C still 0 or 1", exact_values);
  } else {
    c.at_most("E1(C) at 1300 s", norms[0].e1, 0.01);  // the target for D = 5 and 50
    c.at_most("E1(C) at 2600 s", norms[1].e1, 0.01);
  }
  c.finish();
  return rec;
}

CaseRecord box_open_d0(double dx) { return box_open_at("box-open-1d-d0", 0.0, dx); }
CaseRecord box_open_d5(double dx) { return box_open_at("box-open-1d-d5", 5.0, dx); }
CaseRecord box_open_d50(double dx) { return box_open_at("box-open-1d-d50", 50.0, dx); }

// The four Ogata-Banks checks: D = 5 and 50 m^2/s at 1300 and 2600 s, each on a channel
// long enough that the front (u t) and its spread (a few sqrt(2 D t)) stay inside.
CaseRecord ogata_banks(double dx) { return ogata_banks_at("ogata-banks-1d", 5.0, 1300.0, 3200.0, dx); }
CaseRecord ogata_banks_d5_late(double dx) { return ogata_banks_at("ogata-banks-1d-d5-t2600", 5.0, 2600.0, 6000.0, dx); }
CaseRecord ogata_banks_d50(double dx) { return ogata_banks_at("ogata-banks-1d-d50-t1300", 50.0, 1300.0, 4000.0, dx); }
CaseRecord ogata_banks_d50_late(double dx) {
  return ogata_banks_at("ogata-banks-1d-d50-t2600", 50.0, 2600.0, 7000.0, dx);
}

// Issue 5, 2-D: the seed's inclined channel, 1200 m x 400 m, bed slope 0.001 along x, depth
// 5 m, u = 2.9 m/s, Manning n = 0.0319 (u = d^(2/3) S^(1/2) / n = 2.898 m/s). Inflow at x = 0
// imposing the discharge per width q = d u, outflow at x = 1200 m holding d, walls at y = 0 and
// y = 400 m as MVBP polylines (the DEM banks of a real run); a tracer disc R 50 m at (150, 200) m
// with D = 0. After 300 s depth and velocity stay within 1 % of uniform 50 m away from the
// buffers, and the disc's centroid is at x0 + u t within one spacing.
CaseRecord inclined_channel(double dx) {
  const Stopwatch clock;
  constexpr double L = 1200.0, W = 400.0, slope = 0.001, n = 0.0319, d0 = 5.0, t_end = 300.0, radius = 50.0;
  const double u0 = std::pow(d0, 2.0 / 3.0) * std::sqrt(slope) / n;
  const terrain::Dem dem = terrain::Dem::from_function(static_cast<int>(std::lround(L / dx)),
                                                       static_cast<int>(std::lround(W / dx)), dx,
                                                       [](double x, double) { return 10.0 - slope * x; });
  const terrain::BedParticles bed(dem, terrain::Roughness{n, {}, "constant"});
  const terrain::BedSampler sampler(bed);
  const boundaries::VirtualWalls walls({boundaries::WallPolyline{{Vec2(-50, 0), Vec2(L + 50, 0)}, false},
                                        boundaries::WallPolyline{{Vec2(L + 50, W), Vec2(-50, W)}, false}},
                                       0.5 * dx);
  const Vec2 x0(150.0, 200.0);
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<2>(1.2);
  for (double x = 0.5 * dx; x < L; x += dx)
    for (double y = 0.5 * dx; y < W; y += dx) {
      const double c = (Vec2(x, y) - x0).norm() <= radius ? 1.0 : 0.0;
      f.add(x, y, kWaterDensity * d0 * dx * dx / s, kWaterDensity * d0, 1.2 * dx, c);
      f.u.back() = u0;
    }
  integrate::SimulationConfig config;
  config.calibrate_masses = false;
  config.virtual_walls = &walls;
  config.diffusivity.model = transport::DiffusivityModel::kNone;
  OpenBoundary in;
  in.name = "inflow";
  in.start = Vec2(0.0, W);  // the domain (x > 0) on the left of start -> end
  in.end = Vec2(0.0, 0.0);
  in.discharge = TimeSeries::constant(d0 * u0);
  in.discharge_unit = boundaries::DischargeUnit::kPerWidth;
  OpenBoundary out;
  out.name = "outflow";
  out.kind = OpenBoundaryKind::kOutflow;
  out.start = Vec2(L, 0.0);
  out.end = Vec2(L, W);
  out.depth = TimeSeries::constant(d0);
  config.open_boundaries = {in, out};
  config.open_boundary_spacing = dx;
  integrate::Simulation sim(std::move(f), config, &sampler);
  sim.advance(t_end);

  const auto& p = sim.particles();
  double worst_d = 0.0, worst_u = 0.0, cx = 0.0, cy = 0.0, cm = 0.0;
  std::vector<double> num, ex;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    if (p.x[i] > 50.0 && p.x[i] < L - 50.0) {
      worst_d = std::max(worst_d, std::abs(p.depth[i] - d0) / d0);
      worst_u = std::max(worst_u, std::abs(std::hypot(p.u_full[i], p.v_full[i]) - u0) / u0);
      num.push_back(p.depth[i]);
      ex.push_back(d0);
    }
    const double m = p.mass[i] * p.conc[i];
    cx += m * p.x[i];
    cy += m * p.y[i];
    cm += m;
  }
  const Vec2 expected = x0 + Vec2(u0 * t_end, 0.0);
  const double offset = cm > 0.0 ? (Vec2(cx / cm, cy / cm) - expected).norm() : kNaN;
  const ErrorNorms e = error_norms(num, ex);
  CaseRecord rec = make_record("open-channel-2d", 2, "d on the particles 50 m from the buffers at 300 s against 5 m", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, e);
  rec.mass_error = std::abs(sim.pollutant_balance().relative_residual());
  rec.metrics = {{"max_rel_depth_error", worst_d}, {"max_rel_velocity_error", worst_u}, {"disc_offset_m", offset}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_most("max |d - d0| / d0 away from the buffers", worst_d, 0.01);  // issue 5
  c.at_most("max ||v| - u0| / u0 away from the buffers", worst_u, 0.01);
  c.below("disc centroid from x0 + u t (m), one spacing", offset, dx);
  c.at_most("|pollutant balance residual| with the boundary terms", rec.mass_error, 1e-10);
  c.finish();
  return rec;
}

}  // namespace

void add_open_boundary_cases(std::vector<CaseInfo>& out) {
  out.push_back({"open-channel-2d", "seed's inclined channel: uniform flow through inflow/outflow beside walls, tracer disc",
                 2, {40.0, 20.0, 10.0}, 2, false, inclined_channel});
  out.push_back({"open-channel-1d", "uniform flow through inflow and outflow (1 km, u 2 m/s, d 1 m, 2600 s)", 1,
                 {4.0, 2.0, 1.0}, 2, false, uniform_channel});
  out.push_back({"piston-inflow-1d", "velocity inflow on still water: bore state, correct vs original invariant", 1,
                 {4.0, 2.0, 1.0, 0.5}, 2, false, piston_inflow});
  out.push_back({"reflected-bore-1d", "supercritical stream (Fr 2) reflected by a wall: still water above its energy head, t 100 s",
                 1, {4.0, 2.0, 1.0}, 2, true, reflected_bore});
  out.push_back({"ogata-banks-1d", "inflow source against Ogata-Banks, D 5 m2/s, t 1300 s", 1, {4.0, 2.0, 1.0}, 2,
                 false, ogata_banks});
  out.push_back({"box-open-1d-d0", "1-D box through inflow/outflow (8 km), u 2 m/s, D 0, t 1300 and 2600 s", 1,
                 {8.0, 4.0, 2.0}, 2, false, box_open_d0});
  out.push_back({"box-open-1d-d5", "1-D box through inflow/outflow (8 km), u 2 m/s, D 5 m2/s, t 1300 and 2600 s", 1,
                 {8.0, 4.0, 2.0}, 2, false, box_open_d5});
  out.push_back({"box-open-1d-d50", "1-D box through inflow/outflow (8 km), u 2 m/s, D 50 m2/s, t 1300 and 2600 s", 1,
                 {8.0, 4.0, 2.0}, 2, false, box_open_d50});
  out.push_back({"ogata-banks-1d-d5-t2600", "inflow source against Ogata-Banks, D 5 m2/s, t 2600 s", 1,
                 {8.0, 4.0, 2.0, 1.0}, 2, false, ogata_banks_d5_late});
  out.push_back({"ogata-banks-1d-d50-t1300", "inflow source against Ogata-Banks, D 50 m2/s, t 1300 s", 1,
                 {8.0, 4.0, 2.0, 1.0}, 2, false, ogata_banks_d50});
  out.push_back({"ogata-banks-1d-d50-t2600", "inflow source against Ogata-Banks, D 50 m2/s, t 2600 s", 1,
                 {8.0, 4.0, 2.0, 1.0}, 2, false, ogata_banks_d50_late});
}

}  // namespace sphflood::verify::detail
