// The envelope cases' plumbing: registered with the scene cases, and a coarse record carries
// every surface estimate's scores with the default's as its own (the cases themselves run in
// `sphflood verify`, docs/verification.md).
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sphflood/verify/cases.hpp"
#include "sphflood/verify/scene_cases.hpp"

namespace {

using namespace sphflood::verify;

TEST(EnvelopeCases, CoarseStokerRecordScoresEveryEstimate) {
  register_scene_cases();
  for (const char* name : {"envelope-ritter-2d", "envelope-stoker-2d", "envelope-thacker-2d"})
    ASSERT_NE(find_case(name), nullptr) << name;
  const CaseInfo* info = find_case("envelope-stoker-2d");
  const CaseRecord r = run_case(*info, 20.0);  // about a second
  EXPECT_TRUE(r.passed);
  EXPECT_EQ(r.e1, r.metric("shepard_h0.e1_max_depth"));  // the forecast's default
  for (const char* estimate : {"shepard_h0", "shepard", "shepard_full_h", "shepard_clamped_h", "depth_sum"}) {
    const std::string e = estimate;
    EXPECT_GT(r.metric(e + ".e1_max_depth"), 0.0) << e;
    EXPECT_LT(r.metric(e + ".e1_max_depth"), 0.05) << e;  // measured 0.006-0.018 at 20 m
    EXPECT_TRUE(std::isfinite(r.metric(e + ".arrival_mean_abs_s"))) << e;
  }
}

}  // namespace
