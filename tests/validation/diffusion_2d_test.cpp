// Validation: a uniform disc of pollutant diffusing in still water (2-D) against the exact
// convolution solution.
#include <gtest/gtest.h>

#include "case_run.hpp"

namespace {

using namespace sphflood;

TEST(DiscDiffusion, StillWaterMatchesExactSolution) {
  // 100 x 100 m pond, C = 1 inside r < 15 m, D = 1 m^2/s, t = 50 s, particles at 1 m.
  const verify::CaseRecord r = validation::run_case("disc-still-2d", 1.0);
  validation::expect_passed(r);
  // The lattice disc's area differs from pi R^2 by the staircase of its rim; 0.02 leaves room
  // above the measured 0.0145 (peak 0.6866 against 0.6753: the operator diffuses ~3 % too slowly
  // at h = 1.2 dx) for the rim staircase and platform rounding.
  EXPECT_LE(r.e1, 0.02);
  EXPECT_LE(r.mass_error, 1e-10);
  EXPECT_GE(r.min_c, 0.0);
  EXPECT_LE(r.max_c, 1.0);
}

}  // namespace
