// Validation: the 2-D cylindrical dam break on a flat bed keeps its radial symmetry (water
// mass conserved).
#include <gtest/gtest.h>

#include "case_run.hpp"

namespace {

using namespace sphflood;

TEST(CylindricalDamBreak, StaysRadiallySymmetric) {
  // 10 m of water inside r < 30 m, 1 m outside, walls at +-100 m, dx 2 m, t 4 s.
  const verify::CaseRecord r = validation::run_case("cylindrical-dam-break-2d", 2.0);
  validation::expect_passed(r);
  EXPECT_LE(r.mass_error, 1e-12);
  // Measured 0.0083 (the bore front, where the depth changes by a factor 2 within one bin,
  // dominates); 3 % leaves room for platform rounding, while a broken symmetry (a wall or
  // search bug) gives spreads of tens of percent.
  EXPECT_LT(r.metric("sector_spread"), 0.03);
}

}  // namespace
