// `sphflood ensemble` against the exact probability, through the whole solver: a box of
// pollutant advected by uniform flow with D = 0, its centre drawn uniformly on an interval. Each
// member carries its box from [c - w/2, c + w/2] at the release to U T further down, so its
// maximum C is 1 on the sweep [c - w/2, c + w/2 + U T] and 0 elsewhere, and P(max C > 0.5) at x
// is the share of the interval [a, b] whose sweep covers x:
//   P(x) = |[a, b] ∩ [x - w/2 - U T, x + w/2]| / (b - a).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "exact_probability.hpp"
#include "sphflood/ensemble/member_runner.hpp"
#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood::testing;
namespace ensemble = sphflood::ensemble;

// A flat channel 110 m x 8 m of 2 m cells (walls at the DEM's long edges) filled from dry by a
// supercritical inflow, u = 3.5 m/s and d = 0.05 m (Fr = 5: the inflow imposes both), through a
// free outflow. Manning n = 1e-4 leaves the flow uniform (its friction slows it by 7e-5 m/s^2,
// 0.1 % over the run). The uniform state spreads from the inflow at u - c = 2.8 m/s, so by the
// release at 38 s it fills the reach the boxes cross; measured there (x = 10 ... 100 m, every row
// of cells, 40 and 45 s) u = 3.488 ... 3.493 m/s and d = 0.0498 ... 0.0503 m.
struct BoxChannel {
  static constexpr double dx = 2.0, length = 110.0, width = 8.0, x0 = 500000.0, y0 = 4400000.0;
  static constexpr double u = 3.5, release = 38.0, end = 45.0;
  static constexpr double w = 16.0;            // the box's length along the flow (m)
  static constexpr double a = 28.0, b = 68.0;  // its centre's interval, from the inflow (m)
  static constexpr int cols = 55, rows = 4;
  static double travel() { return u * (end - release); }
  static double x(int col) { return (col + 0.5) * dx; }
  // P(x) for sweeps whose rear edge lies `rear` and front edge `front` metres downstream of the
  // exact ones.
  static double exact(double xc, double rear = 0.0, double front = 0.0) {
    const double lo = std::max(a, xc - w / 2 - travel() - front), hi = std::min(b, xc + w / 2 - rear);
    return std::max(0.0, hi - lo) / (b - a);
  }
};

fs::path write_box_scene(const fs::path& dir, int members, int seed) {
  using C = BoxChannel;
  RasterSpec spec;
  spec.width = C::cols;
  spec.height = C::rows;
  spec.gt = {C::x0, C::dx, 0.0, C::y0 + C::width, 0.0, -C::dx};
  write_raster(dir / "dem.tif", spec, [](int, int) { return 0.0; });
  // The source polygon spans the channel's width (and beyond, so that no particle near a wall is
  // missed): the problem is one-dimensional, and the drawn y does not matter.
  std::ofstream(dir / "scene.toml")
      << "roughness = 0.0001\n[dem]\nfile = \"dem.tif\"\n[transport]\nmodel = \"none\"\n"
         "[run]\nduration_s = 45.0\noutput_every_s = 45.0\n"
         "[ensemble]\nmembers = "
      << members << "\nseed = " << seed
      << "\nsampling = \"monte_carlo\"\n"
         "source_polygon = \"500028,4400003.5; 500068,4400003.5; 500068,4400004.5; 500028,4400004.5\"\n"
         "concentration_thresholds = \"0.5\"\n"
         "[[open_boundary]]\nkind = \"inflow\"\nline = [[500000.0, 4400008.0], [500000.0, 4400000.0]]\n"
         "velocity = 3.5\ndepth = 0.05\n"
         "[[open_boundary]]\nkind = \"outflow\"\nline = [[500110.0, 4400000.0], [500110.0, 4400008.0]]\n"
         "[[source]]\npolygon = [[499992.0, 4399998.0], [500008.0, 4399998.0], [500008.0, 4400010.0], "
         "[499992.0, 4400010.0]]\nc0 = 1.0\nstart = 38.0\n";
  return dir / "scene.toml";
}

// Where a row of a member's max C crosses 0.5 going up (rear) and down (front), linear between
// the cells on either side.
struct Edges {
  double rear = NAN, front = NAN;
};
Edges edges_of_row(const std::vector<double>& c, int row) {
  using C = BoxChannel;
  const auto at = [&](int col) { return c[static_cast<std::size_t>(row) * C::cols + col]; };
  int first = -1, last = -1;
  for (int col = 0; col < C::cols; ++col)
    if (at(col) > 0.5) last = col, first = first < 0 ? col : first;
  Edges e;
  if (first > 0) e.rear = C::x(first - 1) + (0.5 - at(first - 1)) / (at(first) - at(first - 1)) * C::dx;
  if (last >= 0 && last + 1 < C::cols) e.front = C::x(last) + (at(last) - 0.5) / (at(last) - at(last + 1)) * C::dx;
  return e;
}

// Runs the ensemble of M members drawn with `seed` into dir/ens and returns that folder.
fs::path run_box_ensemble(const fs::path& dir, int members, int seed) {
  const fs::path out = dir / "ens";
  const fs::path scene = write_box_scene(dir, members, seed);
  const auto r = run_cli("ensemble --scene " + scene.string() + " --out " + out.string() + " --threads 1 --quiet", 900);
  EXPECT_EQ(r.code, 0) << r.output;
  return out;
}

// The mean square of p - P over the uncertain cells, averaged over the disjoint batches of
// `size` members of the ensemble in `out` (0 ... m - 1), each batch's map through the
// ensemble's own reduction.
double batch_mean_square(const fs::path& out, const fs::path& scratch, int m, int size) {
  using C = BoxChannel;
  ensemble::EnsemblePlan plan;
  plan.concentration_thresholds = {0.5};
  double sum = 0.0;
  for (int batch = 0; batch < m / size; ++batch) {
    std::vector<std::int64_t> ids;
    for (int i = batch * size; i < (batch + 1) * size; ++i) ids.push_back(i);
    const auto p = subset_map(out, scratch, ids, plan, "p_concentration_gt_0.5.tif");
    double e2 = 0.0;
    int n = 0;
    for (int k = 0; k < C::rows; ++k)
      for (int col = 0; col < C::cols; ++col) {
        const double exact = C::exact(C::x(col));
        if (exact == 0.0 || exact == 1.0) continue;
        const double d = p[static_cast<std::size_t>(k) * C::cols + col] - exact;
        e2 += d * d, ++n;
      }
    sum += e2 / n;
  }
  return sum / (m / size);
}

const std::vector<double> kBatchSizes{25, 50, 100, 200};

// How far the members' sweep edges lie from the exact ones: the largest |offset| and the mean,
// at the rear and at the front, over every row of every member.
struct SweepBands {
  double rear = 0.0, front = 0.0, rear_mean = 0.0, front_mean = 0.0;
};

SweepBands measure_sweep_bands(const fs::path& out, int m) {
  using C = BoxChannel;
  const auto members = read_members_csv(out);
  EXPECT_EQ(members.size(), static_cast<std::size_t>(m));
  SweepBands b;
  int n = 0;
  for (const auto& row : members) {
    EXPECT_EQ(row.at("status"), "completed");
    const double c = std::stod(row.at("source_x")) - C::x0;
    const auto mc = values_or_zero(ensemble::member_dir(out, std::stoll(row.at("member"))) / "max_concentration.tif");
    if (mc.size() != static_cast<std::size_t>(C::cols * C::rows)) {
      ADD_FAILURE() << "member " << row.at("member") << ": no max_concentration.tif of the channel's size";
      continue;
    }
    for (int k = 0; k < C::rows; ++k) {
      const Edges e = edges_of_row(mc, k);
      if (!std::isfinite(e.rear) || !std::isfinite(e.front)) {
        ADD_FAILURE() << "member " << row.at("member") << " row " << k << ": the sweep has no two edges";
        continue;
      }
      const double dr = e.rear - (c - C::w / 2), df = e.front - (c + C::w / 2 + C::travel());
      b.rear = std::max(b.rear, std::abs(dr));
      b.front = std::max(b.front, std::abs(df));
      b.rear_mean += dr, b.front_mean += df, ++n;
    }
  }
  b.rear_mean /= n, b.front_mean /= n;
  std::printf("[ measured ] box sweep edges against the exact ones over %d rows of %d members: rear mean %+.3f m, "
              "|max| %.3f m; front mean %+.3f m, |max| %.3f m\n",
              C::rows, m, b.rear_mean, b.rear, b.front_mean, b.front);
  return b;
}

// The map, cell by cell: within 3 binomial standard errors of the exact fractions for sweeps
// shrunk and grown by the measured bands (as the lattice allows), and exactly 0 or 1 where both
// bounds are. Counts the cells beyond 3 standard errors of the exact fraction itself.
void expect_map_within_the_bands(const std::vector<double>& p, const SweepBands& b, int m) {
  using C = BoxChannel;
  ASSERT_EQ(p.size(), static_cast<std::size_t>(C::cols * C::rows));
  StandardErrorTally tally;
  for (int k = 0; k < C::rows; ++k)
    for (int col = 0; col < C::cols; ++col) {
      const double xc = C::x(col), got = p[static_cast<std::size_t>(k) * C::cols + col];
      const double exact = C::exact(xc);
      const double lo = C::exact(xc, b.rear, -b.front), hi = C::exact(xc, -b.rear, b.front);
      if (hi == 0.0 || lo == 1.0) {
        EXPECT_EQ(got, lo) << "x " << xc << " row " << k;
        continue;
      }
      EXPECT_GE(got, lo - 3.0 * binomial_se(lo, m) - 1e-12) << "x " << xc << " row " << k << " exact " << exact;
      EXPECT_LE(got, hi + 3.0 * binomial_se(hi, m) + 1e-12) << "x " << xc << " row " << k << " exact " << exact;
      if (exact > 0.0 && exact < 1.0) {
        tally.add(got, exact, m);
      }
    }
  std::printf("[ measured ] box advection through the solver, Monte Carlo M = %d: %d uncertain cells, %d beyond 3 "
              "standard errors of the exact fraction (largest %.2f)\n",
              m, tally.uncertain, tally.beyond, tally.worst);
  EXPECT_GT(tally.uncertain, 100);
}

TEST(EnsembleValidation, BoxAdvectedByUniformFlowMatchesTheExactCoveredFraction) {
  using C = BoxChannel;
  constexpr int m = 200;
  const fs::path dir = fresh_dir("ensemble_box_solver");
  const fs::path out = run_box_ensemble(dir, m, 3);

  // The solver's own error, member by member. The polygon's edge falls anywhere between two
  // rows of particles 2 m apart and the 0.5 crossing lies midway between the last row inside
  // and the first outside, so each edge is off by up to half a spacing, uniformly (sd
  // dx / sqrt(12) = 0.577 m; measured 0.575 m, within -0.99 ... 0.98 m at the rear and
  // -1.05 ... 0.91 m at the front, where the flow's 0.3 % speed deficit adds -0.08 m over the
  // 24.5 m travel).
  const SweepBands bands = measure_sweep_bands(out, m);
  // Half a spacing plus 10 % (the speed deficit and the crossing's linear interpolation).
  EXPECT_LE(bands.rear, 0.55 * C::dx);
  EXPECT_LE(bands.front, 0.55 * C::dx);
  // The lattice offsets average out over the members: no systematic shift of either edge (a
  // flow 1 % too slow would move the front by 0.25 m).
  EXPECT_LT(std::abs(bands.rear_mean), 0.1 * C::dx);
  EXPECT_LT(std::abs(bands.front_mean), 0.1 * C::dx);

  expect_map_within_the_bands(values_or_zero(out / "p_concentration_gt_0.5.tif"), bands, m);

  // The error against M from the disjoint batches of this plan.
  std::vector<double> rms;
  for (double size : kBatchSizes) rms.push_back(std::sqrt(batch_mean_square(out, dir / "batch", m, static_cast<int>(size))));
  const double slope = log_log_slope(kBatchSizes, rms);
  std::printf("[ measured ] box advection error against M: RMS %.4f, %.4f, %.4f, %.4f at M = 25, 50, 100, 200; "
              "slope %.3f\n",
              rms[0], rms[1], rms[2], rms[3], slope);
  // One plan of 200 pins the slope only loosely: over 4000 simulated plans of exact sweeps on
  // this geometry this estimator has mean -0.56, sd 0.18 and 99.8 % of its values in
  // [-1.10, -0.15] (one batch at M = 200). An error that did not fall with M gives ~0.
  EXPECT_GT(slope, -1.10);
  EXPECT_LT(slope, -0.15);
}

// The slope to a tenth needs more draws: 8 plans of 200 (1600 members, 11 min on the shared
// machine), the batch mean squares averaged over the plans. Simulated with exact sweeps, this
// estimator has mean -0.51 and sd 0.07; the lattice's fixed per-cell bias (rms
// (dx / sqrt 12) / (b - a) = 0.0144) flattens sqrt(p (1 - p) / M + 0.0144^2) to -0.45 over
// M = 25 ... 200 (measured -0.432). Run by hand: test_ensemble --gtest_also_run_disabled_tests
// --gtest_filter='*EightPlans*'.
TEST(EnsembleValidation, DISABLED_BoxAdvectionErrorFallsAsOneOverRootMOverEightPlans) {
  constexpr int m = 200, plans = 8;
  std::vector<double> mean_square(kBatchSizes.size(), 0.0);
  for (int s = 0; s < plans; ++s) {
    const fs::path dir = fresh_dir("ensemble_box_solver_plan" + std::to_string(s));
    const fs::path out = run_box_ensemble(dir, m, 100 + s);
    for (std::size_t k = 0; k < kBatchSizes.size(); ++k)
      mean_square[k] += batch_mean_square(out, dir / "batch", m, static_cast<int>(kBatchSizes[k])) / plans;
    fs::remove_all(dir);
  }
  std::vector<double> rms;
  for (double e2 : mean_square) rms.push_back(std::sqrt(e2));
  const double slope = log_log_slope(kBatchSizes, rms);
  std::printf("[ measured ] box advection error against M over %d plans: RMS %.4f, %.4f, %.4f, %.4f at M = 25, 50, "
              "100, 200; slope %.3f\n",
              plans, rms[0], rms[1], rms[2], rms[3], slope);
  EXPECT_NEAR(slope, -0.45, 3.0 * 0.07);
}

}  // namespace
