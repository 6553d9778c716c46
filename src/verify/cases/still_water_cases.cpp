// Still water: the lake at rest over the SWASHES bump (1-D and extruded 2-D, immersed and
// emerged) and pollutant diffusing in still water (1-D box, 2-D disc) against exact solutions.
#include <algorithm>
#include <cmath>

#include "case_support.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/bed_line.hpp"
#include "sphflood/verify/advection_diffusion_1d.hpp"
#include "sphflood/verify/disc_source_2d.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace sphflood::verify::detail {
namespace {

double bump(double x) { return std::max(0.0, 0.2 - 0.05 * (x - 10.0) * (x - 10.0)); }

struct RestResult {
  // Maxima over the third quarter (early) and the last quarter of the run. Velocities grow from
  // round-off (1e-15) by a weakly unstable mode until they reach the MUSCL no-jump threshold
  // of 1e-5 m/s (formulation §2.4: below it Pi_ij vanishes), where Lax-Friedrichs dissipation
  // holds them; measured in 2-D: 1e-14 at 50 s, 1.2e-5 from 80 s on. "Not growing" is
  // checked on the last two quarters, allowing growth up to twice that threshold.
  double max_u_early = 0.0, max_u = 0.0;      // m/s
  double max_eta_early = 0.0, max_eta = 0.0;  // m, |eta - eta0| over the same quarters
  ErrorNorms depth;                           // d against eta0 - b on the particles at the end
  double mass_error = 0.0;
  std::size_t particles = 0;
  long steps = 0;
};

// Runs to t_end, taking every second the largest speed and the largest surface error (away
// from the shoreline particles, d > 1 cm) over the third and the last quarter of the run.
RestResult observe(integrate::Simulation& sim, double eta0, double t_end) {
  RestResult r;
  const double mass0 = sim.water_mass();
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
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.depth[i]);
    ex.push_back(std::max(0.0, eta0 - p.bed[i]));
  }
  r.depth = error_norms(num, ex);
  r.mass_error = std::abs(sim.water_mass() - mass0) / mass0;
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

CaseRecord lake(const std::string& name, int dim, double eta0, double dx) {
  const Stopwatch clock;
  const RestResult r = dim == 1 ? run_lake(eta0, dx, 100.0) : run_lake_2d(eta0, dx, 100.0);
  CaseRecord rec = make_record(name, dim, "d against eta0 - b on the particles at 100 s", dx);
  rec.particles = r.particles;
  rec.steps = r.steps;
  set_norms(rec, r.depth);
  rec.mass_error = r.mass_error;
  rec.metrics = {{"max_u_50_75s", r.max_u_early},
                 {"max_u_75_100s", r.max_u},
                 {"max_eta_error_50_75s", r.max_eta_early},
                 {"max_eta_error_75_100s", r.max_eta}};
  rec.wall_s = clock.seconds();
  // Targets: max|u| <= 1e-3 m/s and max|eta - eta0| <= 1e-3 m over the last quarter, and not
  // growing: the last quarter no worse than 1.5 x the third quarter plus twice the MUSCL
  // no-jump threshold (the level at which the round-off mode saturates, see RestResult).
  Checks c(rec);
  c.at_most("max|u| over 75-100 s (m/s)", r.max_u, 1e-3);
  c.at_most("max|eta - eta0| over 75-100 s (m)", r.max_eta, 1e-3);
  c.at_most("max|u| over 75-100 s against 1.5 x 50-75 s + 2e-5 (m/s)", r.max_u, 1.5 * r.max_u_early + 2e-5);
  c.finish();
  return rec;
}

// 1-D still water, depth 1 m, walls at 0 and 4000 m, C = 1 on [1750, 2250] m, t = 1300 s.
CaseRecord box_still(double D, double dx) {
  const Stopwatch clock;
  const double t_end = 1300.0;
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<1>(1.2);
  for (double x = 0.5 * dx; x < 4000.0; x += dx)
    f.add(x, 0.0, kWaterDensity * dx / s, kWaterDensity, 1.2 * dx, x >= 1750.0 && x <= 2250.0 ? 1.0 : 0.0);
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.walls.x_min = 0.0;
  config.walls.x_max = 4000.0;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  integrate::Simulation sim(std::move(f), config);
  const double m0 = sim.pollutant_mass();
  sim.advance(t_end);
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  double min_c = 1.0, max_c = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(BoxSource1D{1750.0, 2250.0, 1.0, 0.0, D}.concentration(p.x[i], t_end));
    min_c = std::min(min_c, p.conc[i]);
    max_c = std::max(max_c, p.conc[i]);
  }
  const ErrorNorms n = error_norms(num, ex);
  CaseRecord rec = make_record(D == 5.0 ? "box-still-1d-d5" : "box-still-1d-d50", 1, "C on the particles at 1300 s", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, n);
  rec.mass_error = std::abs(sim.pollutant_mass() - m0) / m0;
  rec.min_c = min_c;
  rec.max_c = max_c;
  rec.metrics = {{"diffusion_substeps_last_step", static_cast<double>(sim.last_diffusion_stats().substeps)}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_most("E1(C)", rec.e1, 0.01);  // the seed paper's target for its D = 5, 50 cases
  c.at_most("pollutant mass change", rec.mass_error, 1e-10);
  c.at_least("min C", min_c, 0.0);
  c.finish();
  return rec;
}

// 100 x 100 m pond, depth 1 m, walls; C = 1 inside r < 15 m of (50, 50); D = 1 m^2/s; t = 50 s
// (spread sqrt(4 D t) = 14 m, so the walls stay clean).
CaseRecord disc_still(double dx) {
  const Stopwatch clock;
  const double D = 1.0, t_end = 50.0, s = kernels::lattice_sum<2>(1.2);
  particles::FluidParticles f;
  for (double x = 0.5 * dx; x < 100.0; x += dx)
    for (double y = 0.5 * dx; y < 100.0; y += dx)
      f.add(x, y, kWaterDensity * dx * dx / s, kWaterDensity, 1.2 * dx,
            std::hypot(x - 50.0, y - 50.0) < 15.0 ? 1.0 : 0.0);
  integrate::SimulationConfig config;
  config.walls.x_min = config.walls.y_min = 0.0;
  config.walls.x_max = config.walls.y_max = 100.0;
  config.diffusivity = transport::DiffusivityParameters::isotropic_constant(D);
  integrate::Simulation sim(std::move(f), config);
  const double m0 = sim.pollutant_mass();
  sim.advance(t_end);
  DiscSource2D exact;
  exact.radius = 15.0;
  exact.centre = Vec2(50.0, 50.0);
  exact.velocity = Vec2(0.0, 0.0);
  exact.d_long = exact.d_trans = D;
  const auto& p = sim.particles();
  std::vector<double> num, ex;
  double min_c = 1.0, max_c = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.conc[i]);
    ex.push_back(exact.concentration(p.x[i], p.y[i], t_end));
    min_c = std::min(min_c, p.conc[i]);
    max_c = std::max(max_c, p.conc[i]);
  }
  const ErrorNorms n = error_norms(num, ex);
  CaseRecord rec = make_record("disc-still-2d", 2, "C on the particles at 50 s", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, n);
  rec.mass_error = std::abs(sim.pollutant_mass() - m0) / m0;
  rec.min_c = min_c;
  rec.max_c = max_c;
  rec.metrics = {{"peak_c", max_c}, {"peak_c_exact", exact.concentration(50.0, 50.0, t_end)}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  // The lattice disc's area differs from pi R^2 by the staircase of its rim; 0.02 leaves room
  // above the measured 0.0145 at 1 m (peak 0.6866 against 0.6753: the operator diffuses ~3 %
  // too slowly at h = 1.2 dx) for the rim staircase and platform rounding.
  if (dx <= 1.0) c.at_most("E1(C)", rec.e1, 0.02);
  c.at_most("pollutant mass change", rec.mass_error, 1e-10);
  c.at_least("min C", min_c, 0.0);
  c.at_most("max C", max_c, 1.0);
  c.finish();
  return rec;
}

}  // namespace

void add_still_water_cases(std::vector<CaseInfo>& out) {
  const std::vector<double> s1 = {0.2, 0.1, 0.05, 0.025}, s2 = {0.5, 0.25, 0.125};
  out.push_back({"lake-immersed-1d", "lake at rest, immersed bump (eta 0.5 m), 100 s", 1, s1, 2, false,
                 [](double dx) { return lake("lake-immersed-1d", 1, 0.5, dx); }});
  out.push_back({"lake-emerged-1d", "lake at rest, emerged bump (eta 0.1 m), 100 s", 1, s1, 2, false,
                 [](double dx) { return lake("lake-emerged-1d", 1, 0.1, dx); }});
  out.push_back({"lake-immersed-2d", "lake at rest, immersed bump extruded over 1 m, 100 s", 2, s2, 2, false,
                 [](double dx) { return lake("lake-immersed-2d", 2, 0.5, dx); }});
  out.push_back({"lake-emerged-2d", "lake at rest, emerged bump extruded over 1 m, 100 s", 2, s2, 2, false,
                 [](double dx) { return lake("lake-emerged-2d", 2, 0.1, dx); }});
  // Spacings that divide 250 m, so that the lattice holds the box [1750, 2250] exactly (its
  // edges fall midway between particles); at 4 or 8 m a particle sits on an edge or the box
  // loses one, and the 0.8 % wrong initial mass alone gives E1 = 0.008 (measured).
  const std::vector<double> box = {10.0, 5.0, 2.0, 1.0};
  out.push_back({"box-still-1d-d5", "1-D box in still water, D 5 m2/s, t 1300 s", 1, box, 2, false,
                 [](double dx) { return box_still(5.0, dx); }});
  out.push_back({"box-still-1d-d50", "1-D box in still water, D 50 m2/s, t 1300 s", 1, box, 2, false,
                 [](double dx) { return box_still(50.0, dx); }});
  out.push_back({"disc-still-2d", "2-D disc R 15 m in still water, D 1 m2/s, t 50 s", 2, {4.0, 2.0, 1.0}, 2, false,
                 disc_still});
}

}  // namespace sphflood::verify::detail
