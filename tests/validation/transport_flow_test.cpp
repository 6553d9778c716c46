// Validation: pollutant advection-diffusion in uniform flow on periodic domains (1-D box source,
// 2-D disc, isotropic and flow-aligned D) and the stiff D = 1e4 m^2/s channel [formulation §9].
// The cases check C bounds and the pollutant mass at every step (min_c, max_c and mass_error
// of the records are over every step).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "case_run.hpp"

namespace {

using namespace sphflood;
using validation::expect_passed;
using validation::run_case;

// Every step: 0 <= C <= 1 and the pollutant mass to 1e-12 relative (closed periodic domain).
void expect_bounded_and_conservative(const verify::CaseRecord& r) {
  EXPECT_GE(r.min_c, 0.0);
  EXPECT_LE(r.max_c, 1.0);
  EXPECT_LE(r.mass_error, 1e-12);
}

TEST(BoxInUniformFlow, NoDiffusionKeepsEveryConcentration) {
  const double dx = 1.0, box = 1000.0;
  const verify::CaseRecord r = run_case("box-1d-d0", dx);
  expect_passed(r);
  expect_bounded_and_conservative(r);
  // D = 0: no diffusion work at all, and every particle keeps its C bit for bit; the particles
  // with C = 1, measured from x_a + u t around the period, lie within [-dx, box + dx].
  EXPECT_EQ(r.metric("diffusion_calls"), 0.0);
  for (const char* t : {"_t1300", "_t2600"}) {
    const std::string s(t);
    EXPECT_EQ(r.metric("c_exactly_0_or_1" + s), 1.0) << t;
    EXPECT_EQ(r.metric("ones" + s), r.metric("ones_initial")) << t;
    EXPECT_GE(r.metric("edge_lo_m" + s), -dx) << t;
    EXPECT_LE(r.metric("edge_hi_m" + s), box + dx) << t;
    EXPECT_LE(r.metric("edge_lo_m" + s), dx) << t;
    EXPECT_GE(r.metric("edge_hi_m" + s), box - dx) << t;
  }
}

TEST(BoxInUniformFlow, DiffusionFiftyMatchesErf) {
  const verify::CaseRecord r = run_case("box-1d-d50", 1.0);
  expect_passed(r);
  expect_bounded_and_conservative(r);
  EXPECT_LE(r.e1, 0.01);  // the target for D = 5 and 50, at 1300 s
  EXPECT_LE(r.metric("e1_t2600"), 0.01);
}

TEST(BoxInUniformFlow, DiffusionFiveMatchesErfAndConverges) {
  // Convergence at t = 1300 s over spacings 4, 2, 1 m (the 1 m run is the main case).
  std::vector<double> errors;
  for (double dx : {4.0, 2.0, 1.0}) {
    const verify::CaseRecord r = run_case("box-1d-d5", dx);
    expect_passed(r);
    expect_bounded_and_conservative(r);
    EXPECT_LE(r.e1, 0.01);
    EXPECT_LE(r.metric("e1_t2600"), 0.01);
    errors.push_back(r.e1);
  }
  std::printf("box D 5 observed order: %.2f (4 -> 2 m), %.2f (2 -> 1 m)\n", std::log2(errors[0] / errors[1]),
              std::log2(errors[1] / errors[2]));
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[2], errors[1]);
}

// 2-D disc R = 50 m in uniform flow of 1 m/s at 30 degrees to the lattice, spacing 2.5 m, 60 s.
TEST(DiscInUniformFlow, IsotropicDiffusion) {
  const verify::CaseRecord r = run_case("disc-2d-iso", 2.5);
  expect_passed(r);
  expect_bounded_and_conservative(r);
  EXPECT_LE(r.e1, 0.03);
  EXPECT_NEAR(r.metric("peak_c"), r.metric("peak_c_exact"), 0.02 * r.metric("peak_c_exact"));
}

TEST(DiscInUniformFlow, FlowAlignedTensorDiffusion) {
  const verify::CaseRecord r = run_case("disc-2d-aniso", 2.5);
  expect_passed(r);
  expect_bounded_and_conservative(r);
  EXPECT_LE(r.e1, 0.03);
  EXPECT_NEAR(r.metric("peak_c"), r.metric("peak_c_exact"), 0.02 * r.metric("peak_c_exact"));
}

// Stiff: D = 1e4 m^2/s on the seed paper's 1200 m x 400 m channel at 5 m for 300 s; auto
// stepping goes implicit at every step, and the periodic channel ends fully mixed.
TEST(StiffDiffusion, SeedChannelRunsFastPositiveAndConservative) {
  const verify::CaseRecord r = run_case("stiff-2d", 5.0);
  expect_passed(r);
  EXPECT_GE(r.min_c, 0.0);
  EXPECT_LE(r.max_c, 1.0);
  EXPECT_TRUE(std::isfinite(r.max_c));
  // Mass net of the implicit round-off guard, every step.
  EXPECT_LE(r.mass_error, 1e-12);
  EXPECT_EQ(r.metric("implicit_steps"), static_cast<double>(r.steps));
  EXPECT_LT(r.e1, 1e-3);  // fully mixed by 300 s
}

}  // namespace
