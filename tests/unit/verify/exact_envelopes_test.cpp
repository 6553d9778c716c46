// The exact envelopes (maximum depth, maximum level, arrival) of Ritter, Stoker and Thacker
// against brute-force scans of the exact solutions in time and against the reference CSVs.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sphflood/core/types.hpp"
#include "sphflood/verify/csv_table.hpp"
#include "sphflood/verify/dam_break.hpp"
#include "sphflood/verify/thacker.hpp"

namespace {

using sphflood::verify::CsvTable;
using sphflood::verify::RitterDamBreak;
using sphflood::verify::StokerDamBreak;
using sphflood::verify::StokerParameters;
using sphflood::verify::ThackerPlanar;

constexpr double kNever = std::numeric_limits<double>::infinity();
constexpr double kTime = 50.0;  // s, the reference files' time

std::string reference(const std::string& name) {
  return std::string(SPHFLOOD_TEST_DATA) + "/reference/" + name;
}

// Max over t in [0, t_end] and first t with depth(t) >= level, on `n` + 1 equal time steps.
template <class Depth>
std::pair<double, double> scan(const Depth& depth, double t_end, double level, int n = 20000) {
  double best = 0.0, first = kNever;
  for (int k = 0; k <= n; ++k) {
    const double t = t_end * k / n, d = depth(t);
    best = std::max(best, d);
    if (d >= level && first == kNever) first = t;
  }
  return {best, first};
}

void expect_dam_break_envelopes(const auto& exact, double level) {
  const double step = kTime / 20000;
  for (double x = 10.0; x < 2000.0; x += 37.0) {
    const auto [best, first] = scan([&](double t) { return exact.state(x, t).h; }, kTime, level);
    EXPECT_NEAR(exact.max_depth(x, kTime), best, 1e-12) << "x = " << x;
    const double arrival = exact.arrival(x, level);
    if (first == kNever) {
      EXPECT_GT(arrival, kTime - step) << "x = " << x;
    } else {
      EXPECT_LE(arrival, first + 1e-12) << "x = " << x;
      EXPECT_GT(arrival, first - step - 1e-12) << "x = " << x;
    }
  }
}

TEST(ExactEnvelopes, RitterMatchesAScanInTime) {
  for (double level : {0.05, 1.0, 4.0}) expect_dam_break_envelopes(RitterDamBreak{}, level);
  EXPECT_EQ(RitterDamBreak{}.arrival(1500.0, 4.5), kNever);  // beyond the fan's 4 h_L / 9 at the dam
}

TEST(ExactEnvelopes, StokerMatchesAScanInTime) {
  // 10 | 5 m (the fan stays upstream) at levels under h_R, between h_R and h_m, above h_m.
  for (double level : {2.0, 6.0, 7.5}) expect_dam_break_envelopes(StokerDamBreak{}, level);
  // 10 | 0.1 m: u_m > c_m, so the fan reaches downstream of the dam and deepens past h_m there.
  const StokerDamBreak shallow(StokerParameters{10.0, 0.1});
  ASSERT_GT(shallow.u_middle(), shallow.c_middle());
  for (double level : {0.05, 1.0, 3.0, 4.0}) expect_dam_break_envelopes(shallow, level);
}

TEST(ExactEnvelopes, DamBreakMaximaDownstreamAreTheReferenceProfilesAtFiftySeconds) {
  // Downstream of the dam the depth only rises, so the maximum over [0, 50 s] is the t = 50 s
  // profile of the independent reference files; upstream it is the reservoir's 10 m.
  for (const auto& [file, stoker] : {std::pair{"ritter_dry_t50.csv", false}, std::pair{"stoker_wet_t50.csv", true}}) {
    const auto table = CsvTable::read(reference(file));
    const auto& x = table.column("x");
    const auto& h = table.column("h");
    double worst = 0.0;
    for (std::size_t i = 0; i < table.rows(); ++i) {
      const double m = stoker ? StokerDamBreak{}.max_depth(x[i], kTime) : RitterDamBreak{}.max_depth(x[i], kTime);
      worst = std::max(worst, std::abs(m - (x[i] <= 1000.0 ? 10.0 : h[i])));
    }
    // The files carry 12 significant digits (ritter's profile: measured 5e-12 in dam_break_test).
    EXPECT_LT(worst, 1e-11) << file;
  }
}

TEST(ExactEnvelopes, ThackerMatchesAScanOverAPeriod) {
  const ThackerPlanar exact;
  const double period = exact.period(), step = period / 20000;
  for (double x = 0.13; x < 4.0; x += 0.29)
    for (double y = 0.07; y < 4.0; y += 0.31) {
      const double level = 0.03;
      const auto [best, first] = scan([&](double t) { return exact.depth(x, y, t); }, period, level);
      EXPECT_NEAR(exact.max_depth(x, y), best, 1e-8) << x << ", " << y;  // the scan's phase error, squared
      if (best > 0.0) {
        double top = -1e9;
        for (int k = 0; k <= 20000; ++k) top = std::max(top, exact.surface(x, y, period * k / 20000));
        EXPECT_NEAR(exact.max_surface(x, y), top, 1e-8) << x << ", " << y;
      }
      const double arrival = exact.arrival(x, y, level);
      if (first == kNever) {
        EXPECT_EQ(arrival, kNever) << x << ", " << y;
      } else {
        EXPECT_LE(arrival, first + 1e-12) << x << ", " << y;
        EXPECT_GT(arrival, first - step - 1e-12) << x << ", " << y;
      }
    }
  // The basin centre: rho = eta at every time, h = h0 (1 - eta^2 / a^2) = 0.075 m.
  EXPECT_EQ(exact.arrival(2.0, 2.0, 0.07), 0.0);
  EXPECT_EQ(exact.arrival(2.0, 2.0, 0.08), kNever);
}

TEST(ExactEnvelopes, ThackerMaximaBoundTheReferenceFilesAndMeetThemWhereTheyPeak) {
  // At T/2 the wet centre is at (1.5, 2), at T at (2.5, 2): the points of the row y = 2 with
  // x < 2 peak at T/2, those with x > 2 at T, so there the reference depth is the maximum.
  const ThackerPlanar exact;
  for (const auto& [file, west] : {std::pair{"thacker_planar_tHalfT.csv", true}, std::pair{"thacker_planar_tT.csv", false}}) {
    const auto table = CsvTable::read(reference(file));
    const auto& x = table.column("x");
    const auto& y = table.column("y");
    const auto& h = table.column("h");
    int peaks = 0;
    for (std::size_t i = 0; i < table.rows(); ++i) {
      const double m = exact.max_depth(x[i], y[i]);
      EXPECT_GE(m, h[i] - 1e-15) << file << " " << x[i] << ", " << y[i];
      if (std::abs(y[i] - 2.0) < 1e-9 && (west ? x[i] < 2.0 : x[i] > 2.0) && h[i] > 0.0) {
        EXPECT_NEAR(m, h[i], 1e-15) << file << " " << x[i];
        ++peaks;
      }
    }
    EXPECT_GT(peaks, 30) << file;
  }
}

}  // namespace
