// The ensemble reduction on member rasters made by hand: probabilities, quantiles and the mean
// cell by cell, the same whatever the block size; and the exact-probability validation, a box
// of pollutant advected by uniform flow with D = 0 and its centre drawn uniformly.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <numeric>

#include "sphflood/ensemble/member_runner.hpp"
#include "sphflood/ensemble/reduction.hpp"
#include "sphflood/ensemble/sampling.hpp"
#include "support/raster_files.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood;
using namespace sphflood::ensemble;
using sphflood::testing::RasterSpec;

constexpr double kNodata = -9999.0;

RasterSpec spec(int width, int height) {
  RasterSpec s;
  s.width = width;
  s.height = height;
  s.has_nodata = true;
  return s;
}

// One member's three envelopes from functions of (col, row); NaN means nodata.
void write_member(const fs::path& dir, std::int64_t member, const RasterSpec& s,
                  const std::function<double(int, int)>& depth, const std::function<double(int, int)>& conc,
                  const std::function<double(int, int)>& arrival) {
  const fs::path md = member_dir(dir, member);
  fs::create_directories(md);
  const auto nd = [](const std::function<double(int, int)>& f) {
    return [f](int c, int r) {
      const double v = f(c, r);
      return std::isnan(v) ? kNodata : v;
    };
  };
  sphflood::testing::write_raster(md / "max_depth.tif", s, nd(depth));
  sphflood::testing::write_raster(md / "max_concentration.tif", s, nd(conc));
  sphflood::testing::write_raster(md / "arrival_time.tif", s, nd(arrival));
  // The flood arrives where the pollutant does, 1 s before it (for the flood quantiles).
  sphflood::testing::write_raster(md / "flood_arrival_time.tif", s, nd([arrival](int c, int r) { return arrival(c, r) - 1.0; }));
}

std::vector<float> values(const fs::path& path) {
  const auto r = sphflood::testing::read_raster(path);
  return r.values;
}

EnsemblePlan thresholds(std::vector<double> depth, std::vector<double> conc) {
  EnsemblePlan p;
  p.depth_thresholds = std::move(depth);
  p.concentration_thresholds = std::move(conc);
  return p;
}

TEST(EnsembleReduction, CountsQuantilesAndMeanCellByCell) {
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_reduce_small");
  const RasterSpec s = spec(4, 3);
  const double nan = std::nan("");
  // Member i: depth 0.1 (i + 1) everywhere but column 3 (dry in all); C = i in row 0, dry
  // elsewhere; arrival 10 i in row 0 for i >= 1 (member 0 never arrives).
  const int m = 5;
  for (int i = 0; i < m; ++i)
    write_member(
        dir, i, s, [&](int c, int) { return c == 3 ? nan : 0.1 * (i + 1); },
        [&](int c, int r) { return c == 3 || r > 0 ? nan : double(i); },
        [&](int c, int r) { return c == 3 || r > 0 || i == 0 ? nan : 10.0 * i; });
  const std::vector<std::int64_t> done{0, 1, 2, 3, 4};
  const auto plan = thresholds({0.25}, {1.5});
  const ReductionResult r = reduce_members(dir, done, plan);
  ASSERT_EQ(r.maps.size(), 2u);
  const auto pd = values(dir / "p_depth_gt_0.25.tif");
  const auto pc = values(dir / "p_concentration_gt_1.5.tif");
  const auto mean = values(dir / "mean_max_concentration.tif");
  const auto c50 = values(dir / "max_concentration_p50.tif");
  const auto a10 = values(dir / "arrival_time_p10.tif"), a90 = values(dir / "arrival_time_p90.tif");
  const auto f10 = values(dir / "flood_arrival_time_p10.tif");
  ASSERT_EQ(pd.size(), 12u);
  for (int row = 0; row < 3; ++row)
    for (int col = 0; col < 4; ++col) {
      const int k = row * 4 + col;
      if (col == 3) {  // never wet: nodata in every map
        EXPECT_EQ(pd[k], kNodata);
        EXPECT_EQ(pc[k], kNodata);
        EXPECT_EQ(mean[k], kNodata);
        continue;
      }
      EXPECT_FLOAT_EQ(pd[k], 3.0f / 5.0f);  // depths 0.3, 0.4, 0.5 of 0.1 ... 0.5
      EXPECT_FLOAT_EQ(pc[k], row == 0 ? 3.0f / 5.0f : 0.0f);  // C = 2, 3, 4
      EXPECT_FLOAT_EQ(mean[k], row == 0 ? 2.0f : 0.0f);
      EXPECT_FLOAT_EQ(c50[k], row == 0 ? 2.0f : 0.0f);
      // Arrivals {10, 20, 30, 40, inf}: P10 = 14 (type 7), P90 between 40 and inf: never (nodata).
      EXPECT_FLOAT_EQ(a10[k], row == 0 ? 14.0f : float(kNodata));
      EXPECT_FLOAT_EQ(f10[k], row == 0 ? 13.0f : float(kNodata));
      EXPECT_EQ(a90[k], kNodata);
    }
  // The largest cell and its standard error sqrt(p (1 - p) / M).
  EXPECT_DOUBLE_EQ(r.maps[0].max_p, 0.6);
  EXPECT_EQ(r.maps[0].col, 0);
  EXPECT_EQ(r.maps[0].row, 0);
  EXPECT_NEAR(r.maps[0].standard_error, std::sqrt(0.6 * 0.4 / 5.0), 1e-15);
  // Through the forecast's writer: the grid's CRS and a .qml style beside each map.
  const auto written = sphflood::testing::read_raster(dir / "p_depth_gt_0.25.tif");
  EXPECT_EQ(written.epsg, "32613");
  EXPECT_TRUE(fs::exists(dir / "p_depth_gt_0.25.qml"));

  // One row per block (memory for one row only) reduces to the same bytes.
  const fs::path again = sphflood::testing::fresh_dir("ensemble_reduce_small_blocks");
  fs::create_directories(again / "members");
  for (int i = 0; i < m; ++i) fs::copy(member_dir(dir, i), member_dir(again, i));
  const ReductionResult rb = reduce_members(again, done, plan, 1);
  EXPECT_EQ(rb.rows_per_block, 1);
  EXPECT_EQ(r.rows_per_block, 3);
  EXPECT_EQ(r.files.size(), 12u);  // 2 probabilities, the mean, 3 x 3 quantiles; no gauges here
  for (const auto& f : r.files) EXPECT_EQ(values(dir / f), values(again / f)) << f;
}

// The exact case: a box of width w and C = 1 on a line of cells, advected at U for T with D = 0,
// so that its maximum over time is 1 on [c - w/2, c + w/2 + U T] and 0 elsewhere; its centre c
// is uniform on [a, b]. P(max C > 0.5) at x is the share of [a, b] whose box covers x.
struct BoxCase {
  // Ends off the cell centres and off the strata of a 1-D hypercube (which would make it exact).
  double w = 37.3, travel = 101.7;  // m: the box width and U T
  double a = 203.1, b = 398.7;      // m: the centre's interval
  int cells = 120;
  double dx = 5.0;
  double x(int col) const { return (col + 0.5) * dx; }
  double exact(int col) const {
    const double lo = std::max(a, x(col) - w / 2 - travel), hi = std::min(b, x(col) + w / 2);
    return std::max(0.0, hi - lo) / (b - a);
  }
  bool covered(double c, int col) const { return x(col) >= c - w / 2 && x(col) <= c + w / 2 + travel; }
};

std::vector<double> centres(const BoxCase& box, Sampling sampling, std::int64_t m, std::uint64_t seed) {
  VariedKey v;
  v.key = "centre";
  v.distribution = Distribution::kUniform;
  v.params = {box.a, box.b};
  std::vector<double> out;
  for (double u : unit_samples(sampling, m, 1, seed)) out.push_back(transform(v, u));
  return out;
}

TEST(EnsembleValidation, BoxAdvectionMatchesTheExactCoveredFraction) {
  const BoxCase box;
  const std::int64_t m = 200;
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_box_exact");
  const RasterSpec s = spec(box.cells, 1);
  const auto c = centres(box, Sampling::kMonteCarlo, m, 2026);
  std::vector<std::int64_t> done;
  for (std::int64_t i = 0; i < m; ++i) {
    write_member(
        dir, i, s, [](int, int) { return 1.0; }, [&](int col, int) { return box.covered(c[i], col) ? 1.0 : 0.0; },
        [&](int col, int) { return box.covered(c[i], col) ? 1.0 : std::nan(""); });
    done.push_back(i);
  }
  const auto r = reduce_members(dir, done, thresholds({}, {0.5}));
  const auto p = values(dir / "p_concentration_gt_0.5.tif");
  ASSERT_EQ(p.size(), static_cast<std::size_t>(box.cells));
  double worst = 0.0;
  int inside = 0;
  for (int col = 0; col < box.cells; ++col) {
    const double exact = box.exact(col), se = std::sqrt(exact * (1.0 - exact) / m);
    if (exact == 0.0 || exact == 1.0) {
      EXPECT_EQ(p[col], exact) << "col " << col;  // certain cells are exact
      continue;
    }
    ++inside;
    worst = std::max(worst, std::abs(p[col] - exact) / se);
    EXPECT_LE(std::abs(p[col] - exact), 3.0 * se) << "col " << col << " exact " << exact;
  }
  EXPECT_GT(inside, 40);
  std::printf("box advection, Monte Carlo M = %lld: largest |p - p_exact| = %.2f standard errors over %d cells; "
              "max p %.3f +- %.3f\n",
              static_cast<long long>(m), worst, inside, r.maps[0].max_p, r.maps[0].standard_error);
}

// The Gaussian puff: mass m released at a point at t = 0 in still water of unit depth spreads
// as C(r, t) = m / (4 pi D t) exp(-r^2 / (4 D t)); with D lognormal(D0, sigma), C(r, T) > C* for
// D in (D1, D2), the roots on either side of the maximum at D = r^2 / (4 T), so
// P = Phi((ln D2 - ln D0) / sigma) - Phi((ln D1 - ln D0) / sigma).
struct Puff {
  double mass = 50.0, t = 100.0, d0 = 0.5, sigma = 0.6, c_star = 0.02;
  double conc(double r, double d) const {
    return mass / (4.0 * std::numbers::pi * d * t) * std::exp(-r * r / (4.0 * d * t));
  }
  // The root of C(r, D) = C* in ln D between lo and hi (C - C* changes sign there).
  double root(double r, double lo, double hi) const {
    const double s_lo = conc(r, std::exp(lo)) - c_star;
    for (int k = 0; k < 200; ++k) {
      const double mid = 0.5 * (lo + hi);
      ((conc(r, std::exp(mid)) - c_star > 0) == (s_lo > 0) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  double exact(double r) const {
    const double peak = std::log(r * r / (4.0 * t));
    if (conc(r, std::exp(peak)) <= c_star) return 0.0;
    const auto phi = [](double z) { return 0.5 * std::erfc(-z / std::numbers::sqrt2); };
    const double l1 = root(r, std::log(1e-12), peak), l2 = root(r, peak, std::log(1e12));
    return phi((l2 - std::log(d0)) / sigma) - phi((l1 - std::log(d0)) / sigma);
  }
};

TEST(EnsembleValidation, GaussianPuffWithLognormalDiffusivityMatchesItsClosedForm) {
  const Puff puff;
  const std::int64_t m = 200;
  const int cells = 60;
  const double dx = 1.0;  // cell k at r = (k + 0.5) dx from the release
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_puff_exact");
  const RasterSpec s = spec(cells, 1);
  VariedKey d;
  d.key = "transport.diffusivity";
  d.distribution = Distribution::kLognormal;
  d.params = {puff.d0, puff.sigma};
  const auto u = unit_samples(Sampling::kMonteCarlo, m, 1, 77);
  std::vector<std::int64_t> done;
  for (std::int64_t i = 0; i < m; ++i) {
    const double di = transform(d, u[i]);
    write_member(
        dir, i, s, [](int, int) { return 1.0; }, [&](int col, int) { return puff.conc((col + 0.5) * dx, di); },
        [](int, int) { return std::nan(""); });
    done.push_back(i);
  }
  reduce_members(dir, done, thresholds({}, {puff.c_star}));
  const auto p = values(dir / "p_concentration_gt_0.02.tif");
  ASSERT_EQ(p.size(), static_cast<std::size_t>(cells));
  double worst = 0.0;
  int uncertain = 0;
  for (int col = 0; col < cells; ++col) {
    const double exact = puff.exact((col + 0.5) * dx), se = std::sqrt(exact * (1.0 - exact) / m);
    if (exact < 1e-4 || exact > 1.0 - 1e-4) {
      EXPECT_LE(std::abs(p[col] - exact), 0.02) << "col " << col;  // at most a few of 200 by chance
      continue;
    }
    ++uncertain;
    worst = std::max(worst, std::abs(p[col] - exact) / se);
    EXPECT_LE(std::abs(p[col] - exact), 3.0 * se) << "col " << col << " exact " << exact;
  }
  EXPECT_GT(uncertain, 15);
  std::printf("Gaussian puff, lognormal D, Monte Carlo M = %lld: largest |p - p_exact| = %.2f standard errors over "
              "%d cells\n",
              static_cast<long long>(m), worst, uncertain);
}

// RMS error of the probability over the uncertain cells, averaged over seeds, for M members.
double rms_error(const BoxCase& box, Sampling sampling, std::int64_t m, int seeds) {
  double sum = 0.0;
  for (int s = 0; s < seeds; ++s) {
    const auto c = centres(box, sampling, m, 1000 + s);
    double e2 = 0.0;
    int n = 0;
    for (int col = 0; col < box.cells; ++col) {
      const double exact = box.exact(col);
      if (exact == 0.0 || exact == 1.0) continue;
      int count = 0;
      for (double ci : c) count += box.covered(ci, col);
      const double p = static_cast<double>(count) / static_cast<double>(m);
      e2 += (p - exact) * (p - exact);
      ++n;
    }
    sum += std::sqrt(e2 / n);
  }
  return sum / seeds;
}

// Least-squares slope of log error against log M.
double slope(const std::vector<double>& ms, const std::vector<double>& errors) {
  const std::size_t n = ms.size();
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double x = std::log(ms[k]), y = std::log(errors[k]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

TEST(EnsembleValidation, ErrorFallsAsOneOverRootMForMonteCarlo) {
  // The counting rule of the reduction (count of members whose max C > 0.5, over M) in memory,
  // at M = 25 ... 3200 with 50 seeds each, so that the slope is not one seed's luck.
  const BoxCase box;
  std::vector<double> ms, mc, lhs;
  for (std::int64_t m = 25; m <= 3200; m *= 2) {
    ms.push_back(static_cast<double>(m));
    mc.push_back(rms_error(box, Sampling::kMonteCarlo, m, 50));
    lhs.push_back(rms_error(box, Sampling::kLatinHypercube, m, 50));
  }
  const double s_mc = slope(ms, mc), s_lhs = slope(ms, lhs);
  std::printf("box advection error vs M: Monte Carlo slope %.3f (RMS %.4f at M = 25, %.5f at 3200), Latin hypercube "
              "slope %.3f (%.5f, %.6f)\n",
              s_mc, mc.front(), mc.back(), s_lhs, lhs.front(), lhs.back());
  // Monte Carlo: -1/2 by the binomial variance p (1 - p) / M; measured -0.472 with these seeds
  // (the coarsest M, where p is a multiple of 1/25, flattens it a little).
  EXPECT_NEAR(s_mc, -0.5, 0.08);
  // A one-dimensional Latin hypercube puts one centre in each 1/M of [a, b], so the covered
  // fraction is off by at most about 1/M: slope near -1 (measured -1.000).
  EXPECT_LT(s_lhs, -0.85);
}

}  // namespace
