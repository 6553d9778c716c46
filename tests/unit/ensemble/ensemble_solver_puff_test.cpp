// `sphflood ensemble` against the second exact probability, through the whole solver: a
// puff of pollutant spreading in a lake at rest with a lognormal diffusivity D. With U = 0 the
// concentration at a point x depends on D t only, C = F(x, D t), so the maximum over the run,
// max_{t <= T} F(x, D t), exceeds C* exactly when D T passes tau_1(x), the first root of
// F(x, tau) = C*. With ln D ~ N(ln D0, sigma^2) the probability at x is a lognormal tail,
//   P(x) = 1 - Phi((ln(tau_1(x) / T) - ln D0) / sigma),
// and 0 where F(x, .) never reaches C*. The value at the end, C(x, T) > q, holds for D T between
// the two roots around F's peak: a lognormal mass between two roots, checked at a gauge through
// the ensemble's quantiles. F is the exact solution for the released disc (the Gaussian puff of
// variance r^2 / 4 + 2 D t per axis in the far field) with the basin's walls as mirror images.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "exact_probability.hpp"
#include "sphflood/ensemble/member_runner.hpp"
#include "sphflood/verify/disc_source_2d.hpp"
#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood::testing;
namespace ensemble = sphflood::ensemble;

// A flat 40 m x 40 m basin of 1 m cells (walls at the DEM edge) filled to 0.05 m; a disc source
// of radius 3 m and C0 = 1 at its centre; D ~ lognormal(2 m^2/s, 0.5), 5 s; C* = 0.03 kg/m^3,
// above the fully mixed basin's 0.02 (so that the walls never decide an exceedance).
struct PuffBasin {
  static constexpr double dx = 1.0, size = 40.0, x0 = 500000.0, y0 = 4400000.0;
  static constexpr double radius = 3.0, duration = 5.0, d0 = 2.0, sigma = 0.5, c_star = 0.03;
  static constexpr int cells = 40;
  static constexpr double gauge_x = 8.0, gauge_y = 0.0;  // the gauge, from the basin's centre (m)
  // The source's 32 lattice points (the cell centres within 3 m of the basin's centre) release
  // the mass of a disc of r^2 = 32 dx^2 / pi, 13 % more than the 3 m disc.
  static double equivalent_radius() { return std::sqrt(32.0 / std::numbers::pi) * dx; }
  // A map cell is the Shepard average of the particles under the cubic spline of h = 1.2 dx,
  // which adds its variance per axis, 31 h^2 / 98, to the puff's 2 D t: the maps show F at
  // D t + 31 h^2 / 196.
  static double sampling_tau() { return 31.0 * 1.44 * dx * dx / 196.0; }
  // A cell centre relative to the basin's centre.
  static double x(int col) { return (col + 0.5) * dx - size / 2; }
  static double y(int row) { return size / 2 - (row + 0.5) * dx; }
};

// F(x, tau) of the equivalent disc in the basin: the exact disc solution at D = 1, t = tau, plus
// its mirror images in the four walls (no flux; the corner images add less than 1e-4 of C* where
// the event is decided, 45 m and more away).
class DiscPuff {
 public:
  DiscPuff() {
    disc_.radius = PuffBasin::equivalent_radius();
    disc_.centre = {0.0, 0.0};
    disc_.velocity = {0.0, 0.0};
    disc_.d_long = disc_.d_trans = 1.0;
  }
  double at(double x, double y, double tau) const {
    if (!(tau > 0.0)) return 0.0;
    const double l = PuffBasin::size;
    double c = 0.0;
    for (const auto& [ix, iy] : {std::pair{0.0, 0.0}, {l, 0.0}, {-l, 0.0}, {0.0, l}, {0.0, -l}})
      c += disc_.concentration(x - ix, y - iy, tau);
    return c;
  }
  // The tau of F's peak at (x, y) (outside the disc F rises from 0 and then falls): golden section.
  double peak_tau(double x, double y) const {
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double lo = 1e-3, hi = x * x + y * y;
    for (int k = 0; k < 60; ++k) {
      const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
      if (at(x, y, a) < at(x, y, b))
        lo = a;
      else
        hi = b;
    }
    return 0.5 * (lo + hi);
  }
  // tau_1 for the level c, or +inf where F never reaches it: bisection below the peak.
  double first_root(double x, double y, double tau_peak, double c) const {
    double lo = 1e-6, hi = tau_peak;
    if (at(x, y, hi) <= c) return INFINITY;
    for (int k = 0; k < 60; ++k) (at(x, y, 0.5 * (lo + hi)) > c ? hi : lo) = 0.5 * (lo + hi);
    return 0.5 * (lo + hi);
  }
  // P(max_{t <= T} C > c) at (x, y) when the map shows F at D t + tau_s, ln D ~ N(ln D0, sigma^2).
  double probability(double x, double y, double tau_peak, double c) const {
    using P = PuffBasin;
    const double tau1 = first_root(x, y, tau_peak, c) - P::sampling_tau();
    if (!std::isfinite(tau1)) return 0.0;
    if (tau1 <= 0.0) return 1.0;
    const double z = (std::log(tau1 / P::duration) - std::log(P::d0)) / P::sigma;
    return 0.5 * std::erfc(z / std::numbers::sqrt2);
  }
  // P(C(x, T) > q), the instantaneous value at the end: F at D T + tau_s exceeds q for tau between
  // its two roots around the peak, so P = Phi(z(tau_2)) - Phi(z(tau_1)) with z of the D there.
  double exceedance_at_end(double x, double y, double tau_peak, double q) const {
    using P = PuffBasin;
    const auto phi_of_tau = [](double tau) {
      const double d = (tau - P::sampling_tau()) / P::duration;
      if (!(d > 0.0)) return 0.0;
      return 0.5 * std::erfc(-(std::log(d) - std::log(P::d0)) / P::sigma / std::numbers::sqrt2);
    };
    const double tau1 = first_root(x, y, tau_peak, q);
    if (!std::isfinite(tau1)) return 0.0;
    // Above the peak F falls; 8 standard deviations of ln D up is where the search stops.
    double lo = tau_peak, hi = P::sampling_tau() + P::duration * P::d0 * std::exp(8.0 * P::sigma);
    if (at(x, y, hi) > q) return 1.0 - phi_of_tau(tau1);
    for (int k = 0; k < 60; ++k) (at(x, y, 0.5 * (lo + hi)) > q ? lo : hi) = 0.5 * (lo + hi);
    return phi_of_tau(0.5 * (lo + hi)) - phi_of_tau(tau1);
  }

 private:
  sphflood::verify::DiscSource2D disc_;
};

fs::path write_puff_scene(const fs::path& dir, int members, int seed) {
  using P = PuffBasin;
  RasterSpec spec;
  spec.width = spec.height = P::cells;
  spec.gt = {P::x0, P::dx, 0.0, P::y0 + P::size, 0.0, -P::dx};
  write_raster(dir / "dem.tif", spec, [](int, int) { return 0.0; });
  std::ofstream(dir / "scene.toml") << "[dem]\nfile = \"dem.tif\"\n"
                                       "[water]\nlevel = 0.05\nseed = \"500020,4400020\"\n"
                                       "[transport]\nmodel = \"constant\"\ndiffusivity = 2.0\n"
                                       "[run]\nduration_s = 5.0\noutput_every_s = 5.0\n"
                                       "[output]\ngauges = \"g,500028,4400020\"\n"
                                       "[ensemble]\nmembers = "
                                    << members << "\nseed = " << seed
                                    << "\nsampling = \"monte_carlo\"\n"
                                       "vary = \"transport.diffusivity=lognormal(2.0,0.5)\"\n"
                                       "concentration_thresholds = \"0.03\"\n"
                                       "[[source]]\nx = 500020.0\ny = 4400020.0\nradius = 3.0\nc0 = 1.0\n";
  return dir / "scene.toml";
}

using MemberTable = std::vector<std::map<std::string, std::string>>;
constexpr int kMembers = 200;

// A cell beyond the initial disc's reach (r_eq + 2h), where the maximum is the spreading
// puff's, with the tau of F's peak there; inside that reach it is the release itself, C0 = 1.
struct Cell {
  std::size_t k;
  double x, y, tau_peak;
};

std::vector<Cell> cells_beyond_the_disc(const DiscPuff& puff) {
  using P = PuffBasin;
  const double far = P::equivalent_radius() + 2.4 * P::dx;
  std::vector<Cell> ring;
  for (int rr = 0; rr < P::cells; ++rr)
    for (int cc = 0; cc < P::cells; ++cc)
      if (std::hypot(P::x(cc), P::y(rr)) >= far)
        ring.push_back({static_cast<std::size_t>(rr) * P::cells + cc, P::x(cc), P::y(rr), puff.peak_tau(P::x(cc), P::y(rr))});
  return ring;
}

// The solver's own error, member by member: the largest |max C / F - 1| at the cells that
// decide the event (the exact maximum, F at D T + tau_s up to its peak, within a factor 2 of C*).
double member_error_on_the_map(const fs::path& out, const MemberTable& members, const DiscPuff& puff,
                               const std::vector<Cell>& ring) {
  using P = PuffBasin;
  double worst_rel = 0.0;
  int decided = 0;
  for (const auto& row : members) {
    EXPECT_EQ(row.at("status"), "completed");
    const double d = std::stod(row.at("transport.diffusivity"));
    const auto mc = values_or_zero(ensemble::member_dir(out, std::stoll(row.at("member"))) / "max_concentration.tif");
    if (mc.size() != static_cast<std::size_t>(P::cells * P::cells)) {
      ADD_FAILURE() << "member " << row.at("member") << ": no max_concentration.tif of the basin's size";
      continue;
    }
    for (const Cell& cell : ring) {
      const double exact = puff.at(cell.x, cell.y, std::min(d * P::duration + P::sampling_tau(), cell.tau_peak));
      if (exact < 0.5 * P::c_star || exact > 2.0 * P::c_star) continue;
      worst_rel = std::max(worst_rel, std::abs(mc[cell.k] / exact - 1.0));
      ++decided;
    }
  }
  std::printf("[ measured ] puff: largest |max C / exact - 1| %.4f over %d deciding cells of %zu members\n", worst_rel,
              decided, members.size());
  EXPECT_GT(decided, 1000);
  return worst_rel;
}

// The map, cell by cell: 1 inside the disc, and beyond it within 3 binomial standard errors of
// the exact probabilities for the thresholds C* (1 -+ the members' measured error), which bound
// what the solver's members can give.
void expect_map_matches_the_closed_form(const fs::path& out, const DiscPuff& puff, const std::vector<Cell>& ring,
                                        double member_error) {
  using P = PuffBasin;
  const int m = kMembers;
  const auto p = values_or_zero(out / "p_concentration_gt_0.03.tif");
  ASSERT_EQ(p.size(), static_cast<std::size_t>(P::cells * P::cells));
  for (int rr = 0; rr < P::cells; ++rr)
    for (int cc = 0; cc < P::cells; ++cc) {
      if (std::hypot(P::x(cc), P::y(rr)) < P::equivalent_radius()) {
        EXPECT_EQ(p[static_cast<std::size_t>(rr) * P::cells + cc], 1.0) << "inside the disc, col " << cc << " row " << rr;
      }
    }
  StandardErrorTally tally;
  for (const Cell& cell : ring) {
    const double got = p[cell.k];
    const double exact = puff.probability(cell.x, cell.y, cell.tau_peak, P::c_star);
    const double lo = puff.probability(cell.x, cell.y, cell.tau_peak, P::c_star * (1.0 + member_error));
    const double hi = puff.probability(cell.x, cell.y, cell.tau_peak, P::c_star * (1.0 - member_error));
    EXPECT_GE(got, lo - 3.0 * binomial_se(lo, m) - 1e-12) << "x " << cell.x << " y " << cell.y << " exact " << exact;
    EXPECT_LE(got, hi + 3.0 * binomial_se(hi, m) + 1e-12) << "x " << cell.x << " y " << cell.y << " exact " << exact;
    if (exact > 1e-3 && exact < 1.0 - 1e-3) {
      tally.add(got, exact, m);
    }
  }
  std::printf("[ measured ] puff with lognormal D through the solver, Monte Carlo M = %d: %d uncertain cells, %d "
              "beyond 3 standard errors of the exact probability (largest %.2f)\n",
              m, tally.uncertain, tally.beyond, tally.worst);
  EXPECT_GT(tally.uncertain, 200);
}

// P10, P50 and P90 of C at the gauge at T from gauges_quantiles.csv (empty when missing).
std::vector<double> gauge_quantiles_at_end(const fs::path& out) {
  std::ifstream in(out / "gauges_quantiles.csv");
  std::vector<double> q;
  for (std::string line; std::getline(in, line);)
    if (line.rfind("g,5,", 0) == 0) {
      std::stringstream ls(line);
      std::vector<std::string> f;
      for (std::string field; std::getline(ls, field, ',');) f.push_back(field);
      if (f.size() == 9) q = {std::stod(f[6]), std::stod(f[7]), std::stod(f[8])};
    }
  return q;
}

// At the gauge 8 m from the centre, C(T) rises and then falls with D (its peak in D T lies
// inside the draw), so P(C(T) > q) is the lognormal mass between two roots. The ensemble's
// quantiles of C there must sit where the exact distribution has P(C(T) <= q) = 0.1, 0.5, 0.9,
// within 3 binomial standard errors (the CDF at a sample quantile varies as a share of M draws
// does) widened by the solver's error at the gauge, measured member by member.
void expect_gauge_quantiles_match_the_closed_form(const fs::path& out, const MemberTable& members,
                                                  const DiscPuff& puff) {
  using P = PuffBasin;
  const std::vector<double> q = gauge_quantiles_at_end(out);
  ASSERT_EQ(q.size(), 3u) << "no row for the gauge at 5 s in gauges_quantiles.csv";
  double gauge_rel = 0.0;
  int gauged = 0;
  for (const auto& row : members) {
    const double d = std::stod(row.at("transport.diffusivity"));
    std::ifstream in(ensemble::member_dir(out, std::stoll(row.at("member"))) / "gauges.csv");
    std::string line, at_end;
    while (std::getline(in, line))
      if (line.rfind("5,g,", 0) == 0) at_end = line;  // the time series' row at T = 5 s
    ASSERT_FALSE(at_end.empty()) << "member " << row.at("member") << ": no gauge row at 5 s";
    const double c = std::stod(at_end.substr(at_end.rfind(',') + 1));
    const double exact = puff.at(P::gauge_x, P::gauge_y, d * P::duration + P::sampling_tau());
    if (exact < 0.5 * q[0]) continue;  // far below every quantile: its error decides nothing
    gauge_rel = std::max(gauge_rel, std::abs(c / exact - 1.0));
    ++gauged;
  }
  std::printf("[ measured ] puff gauge: largest |C(T) / exact - 1| %.4f over the %d members above P10 / 2; "
              "P10/P50/P90 of C(T) %.5f %.5f %.5f\n",
              gauge_rel, gauged, q[0], q[1], q[2]);
  EXPECT_LT(gauge_rel, 0.05);  // measured 0.021; the map's cells allow 0.05 too
  const double peak = puff.peak_tau(P::gauge_x, P::gauge_y);
  const auto below = [&](double level) { return 1.0 - puff.exceedance_at_end(P::gauge_x, P::gauge_y, peak, level); };
  const double shares[3] = {0.1, 0.5, 0.9};
  for (int k = 0; k < 3; ++k) {
    const double lo = below(q[k] / (1.0 + gauge_rel)), hi = below(q[k] / (1.0 - gauge_rel));
    // Type 7 interpolates between two order statistics: one more member's share.
    const double band = 3.0 * binomial_se(shares[k], kMembers) + 1.0 / kMembers;
    std::printf("[ measured ] puff gauge: exact P(C(T) <= P%.0f) = %.3f (%.3f ... %.3f with the solver's error)\n",
                100 * shares[k], below(q[k]), lo, hi);
    EXPECT_LE(lo, shares[k] + band) << "quantile " << shares[k];
    EXPECT_GE(hi, shares[k] - band) << "quantile " << shares[k];
  }
}

TEST(EnsembleValidation, GaussianPuffWithLognormalDiffusivityThroughTheSolver) {
  const fs::path dir = fresh_dir("ensemble_puff_solver"), out = dir / "ens";
  const fs::path scene = write_puff_scene(dir, kMembers, 11);
  const auto r = run_cli("ensemble --scene " + scene.string() + " --out " + out.string() + " --threads 1 --quiet", 900);
  ASSERT_EQ(r.code, 0) << r.output;
  const MemberTable members = read_members_csv(out);
  ASSERT_EQ(members.size(), static_cast<std::size_t>(kMembers));
  const DiscPuff puff;
  const std::vector<Cell> ring = cells_beyond_the_disc(puff);
  const double member_error = member_error_on_the_map(out, members, puff, ring);
  // Measured 0.039, at the smallest D (0.51 m^2/s, where the disc and the kernel are least
  // Gaussian; 0.7 % at D0). Each correction matters, measured on single members: without tau_s
  // the maps lie up to 14 % above F (D = 0.8), with r = 3 m instead of r_eq 13 % (the mass),
  // without the wall images 16 % (D = 10.4).
  EXPECT_LT(member_error, 0.05);
  expect_map_matches_the_closed_form(out, puff, ring, member_error);
  expect_gauge_quantiles_match_the_closed_form(out, members, puff);
}

}  // namespace
