// Envelope cases: Ritter, Stoker and Thacker run in 2-D with the forecast's envelope path
// (io::GridSampler, then io::Envelopes, at the forecast's cadence) for each surface estimate,
// and the maximum-depth and flood-arrival rasters compared with the exact envelopes over the
// run; the default estimate also after every step, to show what the cadence costs.
#include "envelope_cases.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "../cases/case_support.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/io/envelope_cadence.hpp"
#include "sphflood/io/envelopes.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/verify/dam_break.hpp"
#include "sphflood/verify/thacker.hpp"

namespace sphflood::verify::detail {
namespace {

using io::SurfaceEstimate;

struct Candidate {
  SurfaceEstimate estimate;
  const char* name;
  bool every_step = false;  // sampled after every step, not at the forecast's cadence
};
// The forecast's default first: its numbers are the record's, every one's are metrics.
constexpr Candidate kCandidates[] = {{SurfaceEstimate::kShepardReferenceH, "shepard_h0"},
                                     {SurfaceEstimate::kShepardReferenceH, "shepard_h0_every_step", true},
                                     {SurfaceEstimate::kShepard, "shepard"},
                                     {SurfaceEstimate::kShepardFullH, "shepard_full_h"},
                                     {SurfaceEstimate::kShepardClampedH, "shepard_clamped_h"},
                                     {SurfaceEstimate::kDepthSum, "depth_sum"}};

// The exact envelopes at every pixel centre (NaN arrival: none within the run).
struct ExactEnvelopes {
  std::vector<double> max_depth, arrival;
};

// The particles as the sampler takes them; `images` copies each once shifted by +-period in y
// (a periodic strip, so that a pixel near its edge sees the particles across it).
struct FieldCopy {
  std::vector<double> x, y, mass, rho, h, h0, u, v, conc, bed;
  io::ParticleFields fields() const { return {x, y, mass, rho, h, h0, u, v, conc, bed}; }
};

void copy_fields(const integrate::Simulation& sim, double y_period, FieldCopy& out) {
  const auto& p = sim.particles();
  const std::size_t n = sim.fluid_count();
  for (auto* v : {&out.x, &out.y, &out.mass, &out.rho, &out.h, &out.h0, &out.u, &out.v, &out.conc, &out.bed})
    v->clear();
  const int copies = y_period > 0.0 ? 3 : 1;
  for (int c = 0; c < copies; ++c) {
    const double shift = c == 0 ? 0.0 : (c == 1 ? y_period : -y_period);
    for (std::size_t i = 0; i < n; ++i) {
      out.x.push_back(p.x[i]);
      out.y.push_back(p.y[i] + shift);
      out.mass.push_back(p.mass[i]);
      out.rho.push_back(p.rho[i]);
      out.h.push_back(p.h[i]);
      out.h0.push_back(p.h0[i]);
      out.u.push_back(p.u_full[i]);
      out.v.push_back(p.v_full[i]);
      out.conc.push_back(p.conc[i]);
      out.bed.push_back(p.bed[i]);
    }
  }
}

// One estimate's scores against the exact envelopes.
struct Score {
  double e1 = 0.0;       // relative L1 of the maximum depth over the exact wet cells
  double linf = 0.0;     // m, largest |max depth - exact| over cells wet in either
  double spike = 0.0;    // m, largest max depth (equally: level) above the exact one
  double arrival_mean = 0.0, arrival_max = 0.0;  // s, |arrival - exact| where both arrive
  double arrival_missed = 0.0;  // fraction of the exact arrivals with none, or one where none is
};

Score score(const io::Envelopes& env, const ExactEnvelopes& ex, double dry_depth) {
  Score s;
  double sum_error = 0.0, sum_exact = 0.0, arrival_sum = 0.0, exact_arrivals = 0.0, missed = 0.0, both = 0.0;
  for (std::size_t k = 0; k < ex.max_depth.size(); ++k) {
    const double num = std::isnan(env.max_depth()[k]) ? 0.0 : env.max_depth()[k];
    const double exact = ex.max_depth[k] >= dry_depth ? ex.max_depth[k] : 0.0;  // the sampler's wet test
    if (exact > 0.0) {
      sum_error += std::abs(num - exact);
      sum_exact += exact;
    }
    if (exact > 0.0 || num > 0.0) s.linf = std::max(s.linf, std::abs(num - exact));
    if (num > 0.0) s.spike = std::max(s.spike, num - exact);
    const double a = env.flood_arrival()[k], b = ex.arrival[k];
    if (!std::isnan(b)) exact_arrivals += 1.0;
    if (std::isnan(a) != std::isnan(b)) missed += 1.0;
    if (!std::isnan(a) && !std::isnan(b)) {
      arrival_sum += std::abs(a - b);
      s.arrival_max = std::max(s.arrival_max, std::abs(a - b));
      both += 1.0;
    }
  }
  s.e1 = sum_exact > 0.0 ? sum_error / sum_exact : kNaN;
  s.arrival_mean = both > 0.0 ? arrival_sum / both : kNaN;
  s.arrival_missed = exact_arrivals > 0.0 ? missed / exact_arrivals : kNaN;
  return s;
}

// A run's set-up: the simulation, the output grid with its bed, and the exact envelopes there.
struct EnvelopeRun {
  std::optional<integrate::Simulation> sim;
  terrain::GeoReference grid;
  std::vector<double> bed;
  ExactEnvelopes exact;
  double t_end = 0.0, dry_depth = 0.001, flood_depth = 0.05;
  double y_period = 0.0;  // > 0: the strip is periodic in y
  double mass_before = 0.0;
};

// Steps the run to t_end, folding the samples (t = 0's, then at the forecast's cadence of
// output.envelope_travel, and the last step's) into one Envelopes per estimate exactly as the
// forecast's observe() does, and scores each.
std::vector<Score> run_envelopes(EnvelopeRun& run) {
  std::vector<io::GridSampler> samplers;
  std::vector<io::Envelopes> envelopes;
  samplers.reserve(std::size(kCandidates));
  envelopes.reserve(std::size(kCandidates));
  for (const Candidate& c : kCandidates) {
    samplers.emplace_back(run.grid, run.bed, run.dry_depth, c.estimate);
    envelopes.emplace_back(run.bed.size(), run.bed, io::EnvelopeThresholds{0.01, run.flood_depth});
  }
  io::EnvelopeCadence cadence(scene::Scene().number("output.envelope_travel"));
  FieldCopy copy;
  const auto observe = [&](double t, double dt, bool force) {
    copy_fields(*run.sim, run.y_period, copy);
    const io::ParticleFields f = copy.fields();
    const bool due = cadence.due(f, t, dt, force);
    for (std::size_t c = 0; c < samplers.size(); ++c)
      if (due || kCandidates[c].every_step) {
        envelopes[c].begin(t);
        samplers[c].sample(f, [&](std::span<const std::size_t> cells) { envelopes[c].update(samplers[c], cells, t); });
      }
  };
  observe(0.0, 0.0, true);
  while (run.sim->time() < run.t_end) {
    run.sim->advance_step(run.t_end);
    observe(run.sim->time(), run.sim->last_dt(), run.sim->time() >= run.t_end);
  }
  std::vector<Score> scores;
  for (const auto& e : envelopes) scores.push_back(score(e, run.exact, run.dry_depth));
  return scores;
}

// The record: the default estimate's E1 (max depth) and every estimate's scores as metrics.
CaseRecord make_envelope_record(const std::string& name, double spacing, const EnvelopeRun& run,
                                const std::vector<Score>& scores, double wall_s) {
  CaseRecord rec = make_record(name, 2, "maximum depth envelope on the output grid (wet cells)", spacing);
  rec.particles = run.sim->fluid_count();
  rec.steps = run.sim->steps();
  rec.e1 = scores[0].e1;
  rec.einf = scores[0].linf;
  rec.mass_error = std::abs(run.sim->water_mass() - run.mass_before) / run.mass_before;
  for (std::size_t c = 0; c < scores.size(); ++c) {
    const std::string n = kCandidates[c].name;
    const Score& s = scores[c];
    rec.metrics.insert(rec.metrics.end(), {{n + ".e1_max_depth", s.e1},
                                           {n + ".linf_max_depth_m", s.linf},
                                           {n + ".spike_m", s.spike},
                                           {n + ".arrival_mean_abs_s", s.arrival_mean},
                                           {n + ".arrival_max_abs_s", s.arrival_max},
                                           {n + ".arrival_missed", s.arrival_missed}});
  }
  rec.wall_s = wall_s;
  return rec;
}

// A one-row grid of 1 m pixels along the channel [0, 2000] at the strip's centre line y_row.
terrain::GeoReference channel_grid(double y_row) {
  terrain::GeoReference g;
  g.width = 2000;
  g.height = 1;
  g.geotransform = {0.0, 1.0, 0.0, y_row + 0.5, 0.0, -1.0};
  return g;
}

// A flat frictionless channel [0, 2000] x [0, 10 dx], periodic in y, walls at both ends, dam
// at 1000 m, on a square lattice of spacing dx (masses from the lattice sum, as the
// cylindrical dam break); h_right = 0 is Ritter.
EnvelopeRun dam_break_channel(double h_left, double h_right, double dx) {
  EnvelopeRun run;
  const double width = 10.0 * dx, s = kernels::lattice_sum<2>(1.2);
  particles::FluidParticles f;
  for (double x = 0.5 * dx; x < 2000.0; x += dx)
    for (double y = 0.5 * dx; y < width; y += dx) {
      const double d = x < 1000.0 ? h_left : h_right;
      if (d > 0.0) f.add(x, y, kWaterDensity * d * dx * dx / s, kWaterDensity * d, 1.2 * dx);
    }
  integrate::SimulationConfig config;
  config.swe.dim = 2;
  config.walls.x_min = 0.0;
  config.walls.x_max = 2000.0;
  config.periodic.y = true;
  config.periodic.y_hi = width;
  config.calibrate_masses = false;
  run.sim.emplace(std::move(f), config);
  run.mass_before = run.sim->water_mass();
  run.y_period = width;
  run.grid = channel_grid(0.5 * width);
  run.bed.assign(2000, 0.0);
  run.t_end = 50.0;
  return run;
}

template <class Exact>
ExactEnvelopes exact_on_channel(const Exact& exact, double t_end, double flood_depth) {
  ExactEnvelopes e;
  for (int k = 0; k < 2000; ++k) {
    const double x = k + 0.5, a = exact.arrival(x, flood_depth);
    e.max_depth.push_back(exact.max_depth(x, t_end));
    e.arrival.push_back(a <= t_end ? a : kNaN);
  }
  return e;
}

void common_checks(Checks& c, const CaseRecord& rec) {
  // Fixed particle masses and nothing leaves the closed channel or basin.
  c.at_most("water mass change", rec.mass_error, 1e-12);
}

// Ritter 10 | 0 m to 50 s; flood arrival at 1 m (the fan's body, not its thin tip, which
// equal-mass particles cannot reach: ritter-1d).
CaseRecord envelope_ritter(double dx) {
  const Stopwatch clock;
  EnvelopeRun run = dam_break_channel(10.0, 0.0, dx);
  run.flood_depth = 1.0;
  run.exact = exact_on_channel(RitterDamBreak{}, run.t_end, run.flood_depth);
  const auto scores = run_envelopes(run);
  CaseRecord rec = make_envelope_record("envelope-ritter-2d", dx, run, scores, clock.seconds());
  Checks c(rec);
  common_checks(c, rec);
  // Targets from the measured 10 and 5 m records (docs/decisions.md): E1 0.066, 0.061 (the lagging
  // front, as in ritter-1d); spike 3.22, 3.20 m, where the dam's initial step, smoothed over
  // 2 h0, lifts the first cells past the dam above the 4.4 m they reach later; arrival 0.14, 0.18 s.
  if (dx <= 10.0) {
    c.at_most("E1(max depth)", rec.e1, 0.075);
    c.at_most("spike (m)", scores[0].spike, 3.5);
    c.at_most("mean |arrival error| (s)", scores[0].arrival_mean, 0.3);
  }
  c.finish();
  return rec;
}

// Stoker 10 | 5 m to 50 s; flood arrival at (h_m + h_R) / 2, the bore's passage.
CaseRecord envelope_stoker(double dx) {
  const Stopwatch clock;
  EnvelopeRun run = dam_break_channel(10.0, 5.0, dx);
  const StokerDamBreak exact;
  run.flood_depth = 0.5 * (exact.h_middle() + 5.0);
  run.exact = exact_on_channel(exact, run.t_end, run.flood_depth);
  const auto scores = run_envelopes(run);
  CaseRecord rec = make_envelope_record("envelope-stoker-2d", dx, run, scores, clock.seconds());
  Checks c(rec);
  common_checks(c, rec);
  // Targets from the measured 10 and 5 m records: E1 0.0039, 0.0028; spike 1.17, 1.21 m (the
  // first oscillation behind the SPH bore, over h_m = 7.27 m); arrival 0.024, 0.015 s.
  if (dx <= 10.0) {
    c.at_most("E1(max depth)", rec.e1, 0.005);
    c.at_most("spike (m)", scores[0].spike, 1.35);
    c.at_most("mean |arrival error| (s)", scores[0].arrival_mean, 0.05);
  }
  c.finish();
  return rec;
}

// Thacker's planar oscillation (the thacker-2d set-up) over one period on a 0.04 m grid over
// [0, 4]^2; dry below 0.1 mm (1e-3 h0), flood arrival at 0.01 m (h0 / 10).
CaseRecord envelope_thacker(double dx) {
  const Stopwatch clock;
  const ThackerPlanar exact;
  const terrain::Dem dem = thacker_dem(exact, dx);
  const terrain::BedParticles bed(dem, terrain::Roughness{0.0, {}, "none"});
  const terrain::BedSampler sampler(bed);
  particles::FluidParticles f = thacker_particles(exact, dem, dx);
  integrate::SimulationConfig config;
  config.swe.dim = 2;
  config.cfl = 0.2;
  EnvelopeRun run;
  run.sim.emplace(std::move(f), config, &sampler);
  run.mass_before = run.sim->water_mass();
  run.t_end = exact.period();
  run.dry_depth = 1e-4;
  run.flood_depth = 0.01;
  const int pixels = 100;
  run.grid.width = run.grid.height = pixels;
  run.grid.geotransform = {0.0, exact.length / pixels, 0.0, exact.length, 0.0, -exact.length / pixels};
  for (int row = 0; row < pixels; ++row)
    for (int col = 0; col < pixels; ++col) {
      const Vec2 p = run.grid.cell_centre_local(col, row);
      const double a = exact.arrival(p.x(), p.y(), run.flood_depth);
      run.bed.push_back(exact.bed(p.x(), p.y()));
      run.exact.max_depth.push_back(exact.max_depth(p.x(), p.y()));
      run.exact.arrival.push_back(a <= run.t_end ? a : kNaN);
    }
  const auto scores = run_envelopes(run);
  CaseRecord rec = make_envelope_record("envelope-thacker-2d", dx, run, scores, clock.seconds());
  Checks c(rec);
  common_checks(c, rec);
  // Targets from the measured 1/30 and 1/60 m records: E1 0.0022, 0.0007; spike 0.23, 0.10 mm;
  // arrival 0.003, 0.001 s.
  if (dx <= 1.0 / 30.0 + 1e-12) {
    c.at_most("E1(max depth)", rec.e1, 0.003);
    c.at_most("spike (m)", scores[0].spike, 5e-4);
    c.at_most("mean |arrival error| (s)", scores[0].arrival_mean, 0.01);
  }
  c.finish();
  return rec;
}

}  // namespace

void add_envelope_cases(std::vector<CaseInfo>& out) {
  out.push_back({"envelope-ritter-2d",
                 "Ritter dam break's envelopes (max depth, flood arrival at 1 m) on the output grid, 2-D strip, 50 s", 2,
                 {20.0, 10.0, 5.0}, 1, false, envelope_ritter});
  out.push_back({"envelope-stoker-2d",
                 "Stoker dam break's envelopes (max depth, arrival of the bore) on the output grid, 2-D strip, 50 s", 2,
                 {20.0, 10.0, 5.0}, 1, false, envelope_stoker});
  out.push_back({"envelope-thacker-2d",
                 "Thacker oscillation's envelopes (max depth, arrival at 0.01 m) on a 0.04 m grid, one period", 2,
                 {1.0 / 15.0, 1.0 / 30.0, 1.0 / 60.0}, 1, false, envelope_thacker});
}

}  // namespace sphflood::verify::detail
