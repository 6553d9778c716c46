// Validation: still water over the SWASHES bump (immersed and emerged) must stay at rest.
#include <gtest/gtest.h>

#include <string>

#include "case_run.hpp"

namespace {

using namespace sphflood;

// Targets: max|u| <= 1e-3 m/s and max|eta - eta0| <= 1e-3 m over the last quarter, and not
// growing: the last quarter no worse than 1.5 x the third quarter plus twice the MUSCL
// no-jump threshold (1e-5 m/s, the level at which the round-off mode saturates; measured in
// 2-D: 1e-14 at 50 s, 1.2e-5 from 80 s on).
void expect_at_rest(const std::string& name, double dx) {
  const verify::CaseRecord r = validation::run_case(name, dx);
  validation::expect_passed(r);
  EXPECT_LE(r.metric("max_u_75_100s"), 1e-3);
  EXPECT_LE(r.metric("max_eta_error_75_100s"), 1e-3);
  EXPECT_LE(r.metric("max_u_75_100s"), 1.5 * r.metric("max_u_50_75s") + 2e-5);
}

TEST(LakeAtRest, ImmersedBump1D) { expect_at_rest("lake-immersed-1d", 0.05); }

TEST(LakeAtRest, EmergedBump1D) { expect_at_rest("lake-emerged-1d", 0.05); }

TEST(LakeAtRest, ImmersedBump2D) { expect_at_rest("lake-immersed-2d", 0.125); }

TEST(LakeAtRest, EmergedBump2D) { expect_at_rest("lake-emerged-2d", 0.125); }

}  // namespace
