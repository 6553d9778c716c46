// Validation: first-order decay and a two-member chain on the 1-D box in uniform flow with
// D = 5 m^2/s, against the box solution times exp(-k t) and Bateman's ingrowth factor
// (src/verify/cases/decay_cases.cpp). The records' min_c and mass_error are over every step.
#include <gtest/gtest.h>

#include "case_run.hpp"

namespace {

using namespace sphflood;

TEST(DecayInUniformFlow, MatchesTheDecayedBoxSolution) {
  const verify::CaseRecord r = validation::run_case("box-1d-d5-decay");
  validation::expect_passed(r);
  EXPECT_LE(r.e1, 0.01);          // the target; measured 1.2e-6 at 1 m, as box-1d-d5
  EXPECT_LE(r.mass_error, 1e-12);  // the largest |relative residual| of the ledger, decayed mass included
  EXPECT_GE(r.min_c, 0.0);
  EXPECT_LE(r.metric("parent_e1_t2600"), 0.01);
  EXPECT_GT(r.metric("parent_decayed_kg"), 0.0);
}

TEST(DecayInUniformFlow, TwoMemberChainMatchesBateman) {
  const verify::CaseRecord r = validation::run_case("chain-1d-d5");
  validation::expect_passed(r);
  EXPECT_LE(r.e1, 0.01);  // the daughter's E1 at 1300 s; the target
  EXPECT_LE(r.metric("daughter_e1_t2600"), 0.01);
  EXPECT_LE(r.metric("parent_e1_t1300"), 0.01);
  EXPECT_LE(r.mass_error, 1e-12);
  EXPECT_GE(r.min_c, 0.0);
  EXPECT_GT(r.metric("daughter_produced_kg"), 0.0);
}

}  // namespace
