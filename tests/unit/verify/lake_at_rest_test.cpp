// Lake at rest over the SWASHES bump, immersed and emerged, against the reference CSVs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sphflood/verify/csv_table.hpp"
#include "sphflood/verify/lake_at_rest.hpp"

namespace {

using sphflood::verify::CsvTable;
using sphflood::verify::LakeAtRestBump;

std::string reference(const std::string& name) {
  return std::string(SPHFLOOD_TEST_DATA) + "/reference/" + name;
}

void expect_matches(const LakeAtRestBump& lake, const std::string& file) {
  const auto table = CsvTable::read(reference(file));
  const auto& x = table.column("x");
  ASSERT_EQ(table.rows(), 2501u);
  double worst_z = 0.0, worst_h = 0.0, worst_u = 0.0;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    worst_z = std::max(worst_z, std::abs(lake.bed(x[i]) - table.column("z")[i]));
    worst_h = std::max(worst_h, std::abs(lake.depth(x[i]) - table.column("h")[i]));
    worst_u = std::max(worst_u, std::abs(lake.state(x[i]).u - table.column("u")[i]));
  }
  // Measured 1.6e-16 (z) and 1.7e-16 (h), both files: round-off of the printed decimals.
  EXPECT_LT(worst_z, 1e-15) << file;
  EXPECT_LT(worst_h, 1e-15) << file;
  EXPECT_EQ(worst_u, 0.0) << file;
}

TEST(LakeAtRestBump, ImmersedMatchesReference) {
  expect_matches(LakeAtRestBump::immersed(), "lake_at_rest_immersed.csv");
}

TEST(LakeAtRestBump, EmergedMatchesReference) {
  expect_matches(LakeAtRestBump::emerged(), "lake_at_rest_emerged.csv");
}

TEST(LakeAtRestBump, SurfaceIsFlatWhereWetAndIslandIsDry) {
  const auto immersed = LakeAtRestBump::immersed();
  EXPECT_DOUBLE_EQ(immersed.bed(10.0), 0.2);
  EXPECT_DOUBLE_EQ(immersed.depth(10.0), 0.3);
  const auto emerged = LakeAtRestBump::emerged();
  // Dry exactly where 0.2 - 0.05 (x - 10)^2 >= 0.1, i.e. |x - 10| <= sqrt(2).
  const double half = std::sqrt(2.0);
  EXPECT_EQ(emerged.depth(10.0), 0.0);
  EXPECT_EQ(emerged.depth(10.0 + half - 1e-9), 0.0);
  EXPECT_GT(emerged.depth(10.0 + half + 1e-6), 0.0);
  for (double x = 0.0; x <= 25.0; x += 0.37) {
    const double h = emerged.depth(x);
    if (h > 0.0) {
      EXPECT_NEAR(h + emerged.bed(x), 0.1, 1e-16);
    }
    EXPECT_NEAR(immersed.depth(x) + immersed.bed(x), 0.5, 1e-16);
  }
}

}  // namespace
