// `sphflood ensemble` against an exact probability through the whole solver: a disc of pollutant
// in a lake at rest (uniform flow at u = 0), D = 0, its centre drawn uniformly from a disc. C
// stays where it was released, so P(max C > 0.5) at a point is the share of the draw disc from
// which the source disc covers it: the lens area of the two circles over the draw disc's area.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"

namespace {

namespace fs = std::filesystem;
using sphflood::testing::read_raster;
using sphflood::testing::run_cli;

// Area of the intersection of circles of radii a and b whose centres are d apart.
double lens_area(double d, double a, double b) {
  if (d >= a + b) return 0.0;
  if (d <= std::abs(a - b)) return std::numbers::pi * std::min(a, b) * std::min(a, b);
  const double alpha = std::acos((d * d + a * a - b * b) / (2.0 * d * a));
  const double beta = std::acos((d * d + b * b - a * a) / (2.0 * d * b));
  const double k = std::sqrt((-d + a + b) * (d + a - b) * (d - a + b) * (d + a + b));
  return a * a * alpha + b * b * beta - 0.5 * k;
}

// A flat 80 m x 80 m basin (2 m cells, walls at the DEM edge) filled to 1 m, transport off; the
// source (radius R = 10 m, C0 = 1) is moved by each member to a point drawn from a disc of
// radius R0 = 12 m about the basin's centre. M = 100 Monte Carlo members of 1 s.
TEST(EnsembleValidation, DiscSourceInALakeAtRestMatchesTheExactCoveredFraction) {
  constexpr double R = 10.0, R0 = 12.0, cell = 2.0, cx = 500040.0, cy = 4400040.0;
  constexpr int m = 100;
  const fs::path dir = sphflood::testing::fresh_dir("ensemble_lake_exact"), out = dir / "ens";
  sphflood::testing::RasterSpec spec;
  spec.width = spec.height = 40;
  spec.gt = {500000.0, cell, 0.0, 4400080.0, 0.0, -cell};
  sphflood::testing::write_raster(dir / "dem.tif", spec, [](int, int) { return 0.0; });
  std::ofstream(dir / "scene.toml") << "[dem]\nfile = \"dem.tif\"\n"
                                       "[water]\nlevel = 1.0\nseed = \"500040,4400040\"\n"
                                       "[transport]\nmodel = \"none\"\n"
                                       "[run]\nduration_s = 1.0\noutput_every_s = 1.0\n"
                                       "[ensemble]\nmembers = "
                                    << m
                                    << "\nseed = 7\nsampling = \"monte_carlo\"\n"
                                       "source_disc = \"500040,4400040,12\"\nconcentration_thresholds = \"0.5\"\n"
                                       "[[source]]\nx = 500040.0\ny = 4400040.0\nradius = 10.0\nc0 = 1.0\n";
  const auto r = run_cli("ensemble --scene " + (dir / "scene.toml").string() + " --out " + out.string() +
                             " --threads 1",
                         600);
  ASSERT_EQ(r.code, 0) << r.output;
  const auto p = read_raster(out / "p_concentration_gt_0.5.tif");
  ASSERT_EQ(p.values.size(), 1600u);
  // The particles of a 2 m lattice inside the source make its edge uncertain by half a spacing:
  // the exact fractions for R -+ 1 m bound the solver's, widened by 3 binomial standard errors.
  int uncertain = 0, outside = 0;
  double worst = 0.0;
  for (int row = 0; row < 40; ++row)
    for (int col = 0; col < 40; ++col) {
      const double x = spec.gt[0] + (col + 0.5) * cell, y = spec.gt[3] - (row + 0.5) * cell;
      const double d = std::hypot(x - cx, y - cy), area = std::numbers::pi * R0 * R0;
      const double exact = lens_area(d, R0, R) / area;
      const double lo = lens_area(d, R0, R - 0.5 * cell) / area, hi = lens_area(d, R0, R + 0.5 * cell) / area;
      const float v = p.values[static_cast<std::size_t>(row) * 40 + col];
      const double got = v == -9999.0f ? 0.0 : v;
      if (hi == 0.0) {
        EXPECT_EQ(got, 0.0) << "x " << x << " y " << y;  // beyond any source: never above 0.5
        ++outside;
        continue;
      }
      if (lo == 1.0) {
        EXPECT_EQ(got, 1.0) << "x " << x << " y " << y;  // covered by every source
        continue;
      }
      ++uncertain;
      const double se_lo = std::sqrt(lo * (1.0 - lo) / m), se_hi = std::sqrt(hi * (1.0 - hi) / m);
      EXPECT_GE(got, lo - 3.0 * se_lo - 1e-12) << "x " << x << " y " << y << " exact " << exact;
      EXPECT_LE(got, hi + 3.0 * se_hi + 1e-12) << "x " << x << " y " << y << " exact " << exact;
      worst = std::max(worst, std::abs(got - exact) / std::max(std::sqrt(exact * (1.0 - exact) / m), 1e-3));
    }
  EXPECT_GT(uncertain, 200);
  EXPECT_GT(outside, 500);
  std::printf("lake at rest, Monte Carlo M = %d: %d uncertain cells, largest |p - p_exact(R)| = %.2f standard errors\n",
              m, uncertain, worst);
}

}  // namespace
