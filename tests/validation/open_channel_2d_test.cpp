// Validation (issue 5): uniform flow down the seed paper's inclined channel through an inflow and
// an outflow, with walls on both banks, and a tracer disc carried by it (library case
// open-channel-2d, src/verify/cases/open_boundary_cases.cpp).
#include <gtest/gtest.h>

#include "case_run.hpp"

namespace {

using namespace sphflood;

// Measured at 10 m: depth within 8.7e-4, speed within 7.9e-4 of uniform after 300 s, disc
// centroid 0.04 m from x0 + u t (targets: 1 % and one spacing).
TEST(OpenChannel2D, UniformFlowStaysUniformAndCarriesADisc) {
  const verify::CaseRecord r = validation::run_case("open-channel-2d");
  validation::expect_passed(r);
  EXPECT_LT(r.metric("max_rel_depth_error"), 0.01);
  EXPECT_LT(r.metric("max_rel_velocity_error"), 0.01);
  EXPECT_LT(r.metric("disc_offset_m"), r.spacing_m);
  EXPECT_LT(r.mass_error, 1e-10);
}

}  // namespace
