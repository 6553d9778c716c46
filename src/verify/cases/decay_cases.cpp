// First-order decay and a two-member decay chain on the 1-D box in uniform flow with D = 5 m^2/s
// [formulation §9.1]: the exact solutions are the box solution times exp(-k t) and, for the
// daughter, times Bateman's ingrowth factor.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "case_support.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/transport/decay.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace sphflood::verify::detail {
namespace {

constexpr double kD = 5.0;                                  // m^2/s, as box-1d-d5
constexpr double kParentRate = std::numbers::ln2 / 1300.0;  // 1/s: half-life 1300 s, the first output time
constexpr double kDaughterRate = std::numbers::ln2 / 2600.0;  // 1/s
constexpr double kYield = 0.8;                              // kg of daughter per kg of parent decayed

// Bateman's two-member solution for a parent starting at 1 and no daughter [Bateman 1910]: the
// daughter's concentration per unit initial parent.
double bateman_factor(double t) {
  return kYield * kParentRate / (kDaughterRate - kParentRate) * (std::exp(-kParentRate * t) - std::exp(-kDaughterRate * t));
}

// Over every step: the smallest C of any species and the largest |relative residual| of any
// species' mass balance (decayed and produced mass included).
struct LedgerWatch {
  double min_c = 1e300, worst_residual = 0.0;
  void observe(const integrate::Simulation& sim) {
    const auto& p = sim.particles();
    for (std::size_t s = 0; s < sim.species().size(); ++s) {
      const auto& c = p.concentration(s);
      const double lo = *std::min_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(sim.fluid_count()));
      min_c = std::isnan(lo) ? lo : std::min(min_c, lo);
      const double r = std::abs(sim.pollutant_balance(s).relative_residual());
      worst_residual = std::isnan(r) ? r : std::max(worst_residual, r);
    }
  }
  void advance(integrate::Simulation& sim, double t_end) {
    while (sim.time() < t_end) {
      sim.advance_step(t_end);
      observe(sim);
    }
  }
};

// E1, E2, Einf of species s against `factor` times the undecayed box solution.
ErrorNorms species_norms(const integrate::Simulation& sim, std::size_t s, double factor) {
  std::vector<double> num, ex;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    num.push_back(p.concentration(s)[i]);
    ex.push_back(factor * box_exact(p.x[i], sim.time(), kD));
  }
  return error_norms(num, ex);
}

// box-1d-d5-decay (chain = false): the box with k = ln 2 / 1300 s. chain-1d-d5 (chain = true):
// the same parent forming a daughter (k = ln 2 / 2600 s, yield 0.8). Runs to 1300 s (the
// record's norms: the daughter's for the chain) and on to 2600 s.
CaseRecord decaying_box(const std::string& name, bool chain, double dx) {
  const Stopwatch clock;
  integrate::SimulationConfig config = box_config(kD);
  transport::Species parent{"parent", "kg/m3", kParentRate, chain ? 1 : -1, chain ? kYield : 0.0};
  config.species = {parent};
  if (chain) config.species.push_back({"daughter", "kg/m3", kDaughterRate, -1, 0.0});
  integrate::Simulation sim(box_particles(dx), config);
  LedgerWatch watch;
  CaseRecord rec = make_record(name, 1, chain ? "daughter C on the particles at 1300 s" : "C on the particles at 1300 s",
                               dx);
  std::vector<ErrorNorms> parent_norms, daughter_norms;
  for (double t : {1300.0, 2600.0}) {
    watch.advance(sim, t);
    parent_norms.push_back(species_norms(sim, 0, std::exp(-kParentRate * t)));
    if (chain) daughter_norms.push_back(species_norms(sim, 1, bateman_factor(t)));
  }
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  set_norms(rec, chain ? daughter_norms[0] : parent_norms[0]);
  rec.mass_error = watch.worst_residual;
  rec.min_c = watch.min_c;
  const auto b0 = sim.pollutant_balance(0);
  rec.metrics = {{"parent_e1_t1300", parent_norms[0].e1},
                 {"parent_e1_t2600", parent_norms[1].e1},
                 {"parent_decayed_kg", b0.decayed},
                 {"parent_in_domain_kg", b0.in_domain}};
  if (chain) {
    const auto b1 = sim.pollutant_balance(1);
    rec.metrics.insert(rec.metrics.end(), {{"daughter_e1_t2600", daughter_norms[1].e1},
                                           {"daughter_produced_kg", b1.produced},
                                           {"daughter_decayed_kg", b1.decayed},
                                           {"daughter_in_domain_kg", b1.in_domain}});
  }
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.at_least("min C of every species over every step", watch.min_c, 0.0);
  // Each species' balance: initial + produced = in domain + decayed, to round-off (the 1e-12).
  c.at_most("largest |relative residual| of a species' mass balance over every step", watch.worst_residual, 1e-12);
  // The target, that of box-1d-d5 itself: decay is exact per step and commutes with the
  // diffusion for a uniform k, so the error is the diffusion's (box-1d-d5: E1 1.2e-6 at 1 m).
  c.at_most("parent E1(C) at 1300 s", parent_norms[0].e1, 0.01);
  c.at_most("parent E1(C) at 2600 s", parent_norms[1].e1, 0.01);
  if (chain) {
    c.at_most("daughter E1(C) at 1300 s", daughter_norms[0].e1, 0.01);
    c.at_most("daughter E1(C) at 2600 s", daughter_norms[1].e1, 0.01);
    c.above("daughter mass formed (kg)", sim.pollutant_balance(1).produced, 0.0);
  }
  c.finish();
  return rec;
}

}  // namespace

void add_decay_cases(std::vector<CaseInfo>& out) {
  const std::vector<double> box = {4.0, 2.0, 1.0};
  out.push_back({"box-1d-d5-decay", "1-D box in uniform flow u 2 m/s, D 5 m2/s, decay half-life 1300 s, t 1300 s", 1,
                 box, 2, true, [](double dx) { return decaying_box("box-1d-d5-decay", false, dx); }});
  out.push_back({"chain-1d-d5", "1-D box, D 5 m2/s, parent half-life 1300 s -> daughter (2600 s, yield 0.8), t 1300 s",
                 1, box, 2, true, [](double dx) { return decaying_box("chain-1d-d5", true, dx); }});
}

}  // namespace sphflood::verify::detail
