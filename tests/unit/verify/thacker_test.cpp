// Thacker's planar oscillation against the reference CSVs at T/2 and T, plus its invariants.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sphflood/core/types.hpp"
#include "sphflood/verify/csv_table.hpp"
#include "sphflood/verify/thacker.hpp"

namespace {

using sphflood::Vec2;
using sphflood::verify::CsvTable;
using sphflood::verify::ThackerPlanar;

std::string reference(const std::string& name) {
  return std::string(SPHFLOOD_TEST_DATA) + "/reference/" + name;
}

TEST(ThackerPlanar, PeriodAndWetCentre) {
  const ThackerPlanar thacker;
  EXPECT_NEAR(thacker.omega(), 1.400714104, 1e-9);
  EXPECT_NEAR(thacker.period(), 4.485701465, 1e-9);
  EXPECT_NEAR(thacker.eta * thacker.omega(), 0.700357, 1e-6);
  const Vec2 half = thacker.wet_centre(0.5 * thacker.period());
  EXPECT_NEAR(half.x(), 1.5, 1e-15);
  EXPECT_NEAR(half.y(), 2.0, 1e-15);
  const Vec2 full = thacker.wet_centre(thacker.period());
  EXPECT_NEAR(full.x(), 2.5, 1e-15);
  EXPECT_NEAR(full.y(), 2.0, 1e-15);
  EXPECT_NEAR(thacker.velocity(0.5 * thacker.period()).y(), -0.700357, 1e-6);
  // Depth h0 at the moving centre, zero on the rim of radius a.
  const double t = 0.3;
  const Vec2 centre = thacker.wet_centre(t);
  EXPECT_NEAR(thacker.depth(centre.x(), centre.y(), t), thacker.h0, 1e-15);
  EXPECT_NEAR(thacker.depth(centre.x() + 0.6, centre.y() + 0.8, t), 0.0, 1e-15);
  EXPECT_EQ(thacker.state(centre.x() + 0.8, centre.y() + 0.8, t).u, 0.0);  // dry
}

TEST(ThackerPlanar, VolumeIsConstant) {
  // Midpoint rule on a 1000 x 1000 grid over [0, 4]^2; the rim of the disc, where h has a
  // kink, limits it: measured 3.3e-7 relative.
  const ThackerPlanar thacker;
  for (double t : {0.0, 1.1, 2.9}) {
    const int n = 1000;
    const double d = thacker.length / n;
    double volume = 0.0;
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) volume += thacker.depth((i + 0.5) * d, (j + 0.5) * d, t) * d * d;
    }
    EXPECT_NEAR(volume, thacker.volume(), 1e-6 * thacker.volume()) << "t = " << t;
  }
  EXPECT_NEAR(thacker.volume(), 0.1570796, 1e-7);
}

void expect_matches(const std::string& file, double t) {
  const ThackerPlanar thacker;
  const auto table = CsvTable::read(reference(file));
  ASSERT_EQ(table.rows(), 101u * 101u);
  const auto& x = table.column("x");
  const auto& y = table.column("y");
  double worst_z = 0.0, worst_h = 0.0, worst_velocity = 0.0;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    const auto state = thacker.state(x[i], y[i], t);
    worst_z = std::max(worst_z, std::abs(thacker.bed(x[i], y[i]) - table.column("z")[i]));
    worst_h = std::max(worst_h, std::abs(state.h - table.column("h")[i]));
    worst_velocity = std::max({worst_velocity, std::abs(state.u - table.column("u")[i]),
                               std::abs(state.v - table.column("v")[i])});
  }
  // Measured 2.2e-16 (z), 9e-17 (h) and 2.75e-13 (u, v: 0.700357051796 has 12 digits).
  EXPECT_LT(worst_z, 1e-15) << file;
  EXPECT_LT(worst_h, 1e-15) << file;
  EXPECT_LT(worst_velocity, 1e-12) << file;
}

TEST(ThackerPlanar, MatchesReferenceAtHalfPeriod) {
  expect_matches("thacker_planar_tHalfT.csv", 0.5 * ThackerPlanar{}.period());
}

TEST(ThackerPlanar, MatchesReferenceAtFullPeriod) {
  expect_matches("thacker_planar_tT.csv", ThackerPlanar{}.period());
}

}  // namespace
