// Validation: a finite box of pollutant diffusing in still water against the erf solution.
#include <gtest/gtest.h>

#include "case_run.hpp"

namespace {

using namespace sphflood;

TEST(BoxDiffusion, StillWaterMatchesErfSolution) {
  for (const char* name : {"box-still-1d-d5", "box-still-1d-d50"}) {
    const verify::CaseRecord r = validation::run_case(name, 2.0);
    validation::expect_passed(r);
    EXPECT_LE(r.e1, 0.01) << name;  // the seed paper's target for its D = 5, 50 cases
    EXPECT_LE(r.mass_error, 1e-10);
    EXPECT_GE(r.min_c, 0.0);
  }
}

}  // namespace
