// Pollutant advection-diffusion in uniform flow on periodic domains (1-D box source with
// D = 0, 5, 50; 2-D disc with isotropic and flow-aligned D) and the stiff D = 1e4 m^2/s channel
// [formulation §9].
#include <algorithm>
#include <cmath>
#include <numbers>

#include "case_support.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/verify/advection_diffusion_1d.hpp"
#include "sphflood/verify/disc_source_2d.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace sphflood::verify::detail {
namespace {

// The extremes of C and the largest relative drift of the pollutant mass from m0, over every
// step of the run so far (the closed periodic domains conserve it to round-off).
struct StepWatch {
  double min_c = 1e300, max_c = -1e300, mass_drift = 0.0;
  double m0 = 0.0;
  // Subtract the implicit solver's round-off guard from the mass (it is part of the balance).
  bool net_of_guard = false;

  void observe(const integrate::Simulation& sim) {
    const auto& c = sim.particles().conc;
    const auto [lo, hi] = std::minmax_element(c.begin(), c.begin() + sim.fluid_count());
    // A NaN never compares, so it is carried into the extremes explicitly.
    min_c = std::isnan(*lo) ? *lo : std::min(min_c, *lo);
    max_c = std::isnan(*hi) ? *hi : std::max(max_c, *hi);
    double mass = sim.pollutant_mass();
    if (net_of_guard) mass -= sim.transport_totals().clamp_mass;
    const double drift = std::abs(mass - m0) / m0;
    mass_drift = std::isnan(drift) ? drift : std::max(mass_drift, drift);
  }
  void advance(integrate::Simulation& sim, double t_end) {
    while (sim.time() < t_end) {
      sim.advance_step(t_end);
      observe(sim);
    }
  }
};

}  // namespace

// ---------------------------------------------------------------------------------------------
// 1-D box source [formulation §9.1]: u = 2 m/s, depth 1 m, flat frictionless bed, periodic
// domain [0, 4000) m, C = 1 on [1000, 2000] m. The exact periodic solution is the free-space
// erf solution summed over the images x + k L (|k| <= 3 is far more than enough).
double box_exact(double x, double t, double D) {
  const BoxSource1D box{kBoxA, kBoxB, 1.0, kBoxU, D};
  double c = 0.0;
  for (int k = -3; k <= 3; ++k) c += box.concentration(x + k * kBoxL, t);
  return c;
}

particles::FluidParticles box_particles(double dx) {
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<1>(1.2);
  for (double x = 0.5 * dx; x < kBoxL; x += dx) {
    f.add(x, 0.0, kWaterDensity * dx / s, kWaterDensity, 1.2 * dx, x >= kBoxA && x <= kBoxB ? 1.0 : 0.0);
    f.u.back() = kBoxU;
  }
  return f;
}

integrate::SimulationConfig box_config(double D) {
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.periodic.x = true;
  config.periodic.x_lo = 0.0;
  config.periodic.x_hi = kBoxL;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  // Uniform flow over a flat bed: CFL 0.4 (the upper end of formulation §5's range) keeps it
  // exactly uniform and halves the run time; the diffusion sub-steps are set by their own bound.
  config.cfl = 0.4;
  return config;
}

integrate::Simulation box_simulation(double D, double dx) { return integrate::Simulation(box_particles(dx), box_config(D)); }

namespace {

ErrorNorms box_norms(const integrate::Simulation& sim, double D) {
  std::vector<double> num, ex;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(box_exact(p.x[i], sim.time(), D));
  }
  return error_norms(num, ex);
}

// D = 0: the particles with C = 1, measured from x_a + u t around the period, span [lo, hi];
// `exact` says whether every C is still exactly 0 or 1.
struct BoxEdges {
  double lo = kBoxL, hi = -kBoxL;
  std::size_t ones = 0;
  bool exact = true;
};

BoxEdges box_edges(const integrate::Simulation& sim, double t) {
  BoxEdges e;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    if (p.conc[i] != 0.0 && p.conc[i] != 1.0) e.exact = false;
    if (p.conc[i] != 1.0) continue;
    ++e.ones;
    // Offset from x_a + u t, taken into [-L/2, L/2) (the box occupies [0, 1000] of it).
    double s = std::fmod(p.x[i] - (kBoxA + kBoxU * t), kBoxL);
    if (s < -0.5 * kBoxL) s += kBoxL;
    if (s >= 0.5 * kBoxL) s -= kBoxL;
    e.lo = std::min(e.lo, s);
    e.hi = std::max(e.hi, s);
  }
  return e;
}

// Runs to 1300 s (the record's norms) and on to 2600 s (two more transits of the box through
// the period), checking C bounds and mass at every step.
CaseRecord box_uniform(const std::string& name, double D, double dx) {
  const Stopwatch clock;
  integrate::Simulation sim = box_simulation(D, dx);
  std::size_t ones0 = 0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) ones0 += sim.particles().conc[i] == 1.0;
  StepWatch watch;
  watch.m0 = sim.pollutant_mass();
  CaseRecord rec = make_record(name, 1, "C on the particles at 1300 s", dx);
  std::vector<BoxEdges> edges;
  std::vector<ErrorNorms> norms;
  for (double t : {1300.0, 2600.0}) {
    watch.advance(sim, t);
    norms.push_back(box_norms(sim, D));
    edges.push_back(box_edges(sim, t));
  }
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, norms[0]);
  rec.mass_error = watch.mass_drift;
  rec.min_c = watch.min_c;
  rec.max_c = watch.max_c;
  rec.metrics = {{"e1_t2600", norms[1].e1},
                 {"diffusion_calls", static_cast<double>(sim.transport_totals().calls)},
                 {"explicit_substeps", static_cast<double>(sim.transport_totals().explicit_substeps)}};
  if (D == 0.0)
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string t = k == 0 ? "_t1300" : "_t2600";
      rec.metrics.emplace_back("edge_lo_m" + t, edges[k].lo);
      rec.metrics.emplace_back("edge_hi_m" + t, edges[k].hi);
      rec.metrics.emplace_back("ones" + t, static_cast<double>(edges[k].ones));
      rec.metrics.emplace_back("c_exactly_0_or_1" + t, edges[k].exact ? 1.0 : 0.0);
    }
  rec.metrics.emplace_back("ones_initial", static_cast<double>(ones0));
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_least("min C over every step", watch.min_c, 0.0);
  c.at_most("max C over every step", watch.max_c, 1.0);
  c.at_most("pollutant mass drift over every step", watch.mass_drift, 1e-12);
  if (D == 0.0) {
    // No diffusion work at all, and every particle keeps its C bit for bit; the box edges lie
    // within one spacing of x_a + u t and x_b + u t.
    c.equal("flow steps with diffusion work", static_cast<double>(sim.transport_totals().calls), 0.0);
    for (std::size_t k = 0; k < 2; ++k) {
      const std::string t = k == 0 ? " at 1300 s" : " at 2600 s";
      c.holds("every C still 0 or 1" + t, edges[k].exact);
      c.equal("particles with C = 1" + t, static_cast<double>(edges[k].ones), static_cast<double>(ones0));
      c.at_least("rear edge offset (m)" + t, edges[k].lo, -dx);
      c.at_most("rear edge offset (m)" + t, edges[k].lo, dx);
      c.at_least("front edge offset - box (m)" + t, edges[k].hi - (kBoxB - kBoxA), -dx);
      c.at_most("front edge offset - box (m)" + t, edges[k].hi - (kBoxB - kBoxA), dx);
    }
  } else {
    c.at_most("E1(C) at 1300 s", norms[0].e1, 0.01);  // the target for D = 5 and 50
    c.at_most("E1(C) at 2600 s", norms[1].e1, 0.01);
  }
  c.finish();
  return rec;
}

// ---------------------------------------------------------------------------------------------
// 2-D disc [formulation §9.4]: R = 50 m, C0 = 1, uniform flow of 1 m/s at 30 degrees to the
// particle lattice, depth 1 m, doubly periodic 400 m x 400 m box, t = 60 s. The exact periodic
// solution is the free-plane one summed over the 3 x 3 nearest images.
CaseRecord disc_uniform(const std::string& name, double d_long, double d_trans, double dx) {
  const Stopwatch clock;
  const double L = 400.0, t_end = 60.0, speed = 1.0, angle = std::numbers::pi / 6.0;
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
  integrate::Simulation sim(std::move(f), config);
  StepWatch watch;
  watch.m0 = sim.pollutant_mass();
  watch.advance(sim, t_end);
  DiscSource2D exact;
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
  double peak = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(periodic_exact(p.x[i], p.y[i]));
    peak = std::max(peak, p.conc[i]);
  }
  const Vec2 moved = centre + t_end * velocity;
  const double peak_exact = periodic_exact(moved.x(), moved.y());
  const ErrorNorms n = error_norms(num, ex);
  const auto& tt = sim.transport_totals();
  CaseRecord rec = make_record(name, 2, "C on the particles at 60 s", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, n);
  rec.mass_error = watch.mass_drift;
  rec.min_c = watch.min_c;
  rec.max_c = watch.max_c;
  rec.metrics = {{"peak_c", peak},
                 {"peak_c_exact", peak_exact},
                 {"explicit_substeps", static_cast<double>(tt.explicit_substeps)},
                 {"tensor_steps", static_cast<double>(tt.tensor_steps)}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_least("min C over every step", watch.min_c, 0.0);
  c.at_most("max C over every step", watch.max_c, 1.0);
  c.at_most("pollutant mass drift over every step", watch.mass_drift, 1e-12);
  // Measured at 2.5 m: E1(C) 0.0059 and the peak within 0.3 % for both tensors.
  if (dx <= 2.5) {
    c.at_most("E1(C)", n.e1, 0.03);
    c.near("peak C", peak, peak_exact, 0.02 * peak_exact);
  }
  c.finish();
  return rec;
}

// ---------------------------------------------------------------------------------------------
// Stiff: the seed paper's D = 1e4 m^2/s on its 1200 m x 400 m channel (walls at y = 0, 400 m,
// periodic in x in place of its inflow/outflow; flat frictionless bed; u = 2.9 m/s, depth 5 m)
// for 300 s, disc R = 50 m at (200, 200) m. The explicit bound is ~1e-3 s against a flow step
// of ~0.1 s at 5 m; auto stepping goes implicit. By 300 s (D t / L^2 = 2) the periodic channel
// is fully mixed: C -> pi R^2 / (L W) everywhere (to ~e^{-80}).
CaseRecord stiff(double dx) {
  const Stopwatch clock;
  const double L = 1200.0, W = 400.0, t_end = 300.0;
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
  integrate::Simulation sim(std::move(f), config);
  StepWatch watch;
  watch.m0 = sim.pollutant_mass();
  watch.net_of_guard = true;  // exchanges are antisymmetric; the implicit guard is in the balance
  double volume = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) volume += sim.particles().mass[i] / kWaterDensity;
  const double mean = watch.m0 / volume;
  double c_max0 = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) c_max0 = std::max(c_max0, sim.particles().conc[i]);
  watch.advance(sim, t_end);
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) num.push_back(p.conc[i]), ex.push_back(mean);
  const ErrorNorms n = error_norms(num, ex);
  const auto& tt = sim.transport_totals();
  CaseRecord rec = make_record("stiff-2d", 2, "C on the particles at 300 s against the fully mixed mean", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, n);
  rec.mass_error = watch.mass_drift;
  rec.min_c = watch.min_c;
  rec.max_c = watch.max_c;
  rec.metrics = {{"implicit_steps", static_cast<double>(tt.implicit_steps)},
                 {"cg_iterations", static_cast<double>(tt.cg_iterations)},
                 {"clamp_mass_kg", tt.clamp_mass},
                 {"final_mass_error", std::abs(sim.pollutant_mass() - watch.m0) / watch.m0}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_least("min C over every step", watch.min_c, 0.0);
  c.at_most("max C over every step", watch.max_c, c_max0);
  c.holds("C finite over every step", std::isfinite(watch.max_c) && std::isfinite(watch.min_c));
  c.at_most("pollutant mass drift (net of the implicit guard) over every step", watch.mass_drift, 1e-12);
  // At 5 m the explicit bound (~1e-3 s) is a hundredth of the flow step, so every step goes
  // implicit; at 20 m the bound is 16 times larger and the short last step stays explicit
  // (measured: 309 of 310 implicit), so the count is a target from 5 m down.
  if (dx <= 5.0)
    c.equal("implicit steps - flow steps", static_cast<double>(tt.implicit_steps - sim.steps()), 0.0);
  c.below("E1(C) against fully mixed", n.e1, 1e-3);  // fully mixed by 300 s
  c.finish();
  return rec;
}

}  // namespace

void add_transport_cases(std::vector<CaseInfo>& out) {
  const std::vector<double> box = {4.0, 2.0, 1.0};
  out.push_back({"box-1d-d0", "1-D box in uniform flow u 2 m/s, D 0, t 1300 and 2600 s", 1, box, 2, false,
                 [](double dx) { return box_uniform("box-1d-d0", 0.0, dx); }});
  out.push_back({"box-1d-d5", "1-D box in uniform flow u 2 m/s, D 5 m2/s, t 1300 s (and 2600 s)", 1, box, 2, true,
                 [](double dx) { return box_uniform("box-1d-d5", 5.0, dx); }});
  out.push_back({"box-1d-d50", "1-D box in uniform flow u 2 m/s, D 50 m2/s, t 1300 s (and 2600 s)", 1, box, 2,
                 false, [](double dx) { return box_uniform("box-1d-d50", 50.0, dx); }});
  const std::vector<double> disc = {10.0, 5.0, 2.5};
  out.push_back({"disc-2d-iso", "2-D disc R 50 m in uniform flow 1 m/s at 30 deg, D 10 m2/s, t 60 s", 2, disc, 2,
                 false, [](double dx) { return disc_uniform("disc-2d-iso", 10.0, 10.0, dx); }});
  out.push_back({"disc-2d-aniso", "2-D disc R 50 m in uniform flow 1 m/s at 30 deg, D_L 20, D_T 2 m2/s, t 60 s", 2,
                 disc, 2, false, [](double dx) { return disc_uniform("disc-2d-aniso", 20.0, 2.0, dx); }});
  out.push_back({"stiff-2d", "stiff D 1e4 m2/s, 1200 x 400 m channel, t 300 s", 2, {20.0, 10.0, 5.0}, 2, false,
                 stiff});
}

}  // namespace sphflood::verify::detail
