// Validation: walls along oblique polylines (MVBP) hold water at rest and contain a dam break.
#include <gtest/gtest.h>

#include "case_run.hpp"

namespace {

using namespace sphflood;

TEST(VirtualWalls, ObliqueBasinHoldsWaterAtRest) {
  // A square basin of side 20 m rotated by 30 degrees, 1 m of still water, dx 0.5 m, 10 s.
  const verify::CaseRecord r = validation::run_case("basin-at-rest-2d", 0.5);
  validation::expect_passed(r);
  EXPECT_EQ(r.metric("outside"), 0.0);
  EXPECT_EQ(r.particles, 1600u);
  EXPECT_LT(r.metric("max_u"), 0.05);
}

TEST(VirtualWalls, ObliqueBasinContainsADamBreak) {
  const verify::CaseRecord r = validation::run_case("basin-dam-break-2d", 0.5);
  validation::expect_passed(r);
  EXPECT_EQ(r.metric("outside"), 0.0);
  EXPECT_EQ(r.particles, 1600u);
  EXPECT_LE(r.mass_error, 1e-12);
}

}  // namespace
