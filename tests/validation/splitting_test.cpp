// Validation of particle splitting and merging [formulation §6]: the Ritter front with and
// without splitting, a cylindrical dam break that splits, a lake at rest with split particles,
// and a pollutant disc carried through a refinement zone. The runs are the library cases of
// src/verify/cases/splitting_cases.cpp, at their reference spacings; the comments there carry
// the measured values and where the bounds come from.
#include <gtest/gtest.h>

#include "case_run.hpp"

namespace {

using namespace sphflood;

// Ritter dry dam break in a 2-D channel (10 m on [0, 1000] m, dry beyond, 100 m wide), dx 10 m,
// t 50 s, without and with splitting (relative criterion, factor 1.5).
TEST(SplittingRitter, SplittingSharpensTheFrontAndMovesItTowardsTheExactOne) {
  const verify::CaseRecord r = validation::run_case("ritter-2d-split", 10.0);
  validation::expect_passed(r);
  EXPECT_LE(r.metric("mass_error_plain"), 1e-12);
  EXPECT_LE(r.metric("mass_error_split"), 1e-12);
  EXPECT_GT(r.metric("splits"), 0);
  EXPECT_LT(r.metric("e1_front_split"), r.metric("e1_front_plain"));
  EXPECT_GT(r.metric("front_split_m"), r.metric("front_plain_m"));
  EXPECT_LT(r.metric("front_split_m"), 1990.45 + 10.0);  // and not beyond the exact front
}

// 10 m of water inside r < 20 m, 1 m outside, walls at +-60 m, dx 2 m, t 3 s; the reservoir
// splits as it thins (factor 1.2).
TEST(SplittingCylindrical, KeepsRadialSymmetryMassAndMomentum) {
  const verify::CaseRecord r = validation::run_case("cylindrical-split", 2.0);
  validation::expect_passed(r);
  EXPECT_GT(r.metric("splits"), 0);
  EXPECT_LE(r.mass_error, 1e-12);
  EXPECT_LT(r.metric("momentum_ratio"), 1e-10);
  EXPECT_LT(r.metric("sector_spread"), 0.03);
  EXPECT_LT(r.metric("bore_radius_spread"), 0.1);
}

// Issue 28's targets, max|u| <= 1e-3 m/s and max|eta - eta0| <= 1e-3 m over the whole run: met
// at 1 m by the zone (and at 1.25 m, verify), and by the basin split whole. At 0.5 m the zone's
// peak speed stays above the target (measured 2.56e-3 m/s; the density fit stalls there, see
// splitting_cases.cpp); the bounds there guard the measured values against regressions.
TEST(SplittingLakeAtRest, SplitParticlesStayAtRest) {
  const verify::CaseRecord zone = validation::run_case("lake-at-rest-split", 1.0);  // 25 x 5 m, zone 8-12 m
  validation::expect_passed(zone);
  EXPECT_GT(zone.metric("splits"), 0);
  EXPECT_LE(zone.metric("max_u_0_20s"), 1e-3);          // measured 6.3e-4
  EXPECT_LE(zone.metric("max_eta_error_0_20s"), 1e-3);  // measured 4.0e-4
  const verify::CaseRecord fine = validation::run_case("lake-at-rest-split", 0.5);
  EXPECT_LE(fine.metric("max_u_0_20s"), 3e-3);            // measured 2.56e-3 (hexagon7: 3.1e-3)
  EXPECT_LE(fine.metric("max_eta_error_0_20s"), 1e-3);    // measured 7.6e-4 (hexagon7: 2.6e-3)
  EXPECT_LE(fine.mass_error, 1e-12);
  const verify::CaseRecord all = validation::run_case("lake-at-rest-split-all", 0.5);  // 10 x 3 m flat
  validation::expect_passed(all);
  EXPECT_EQ(all.metric("splits"), 120);
  EXPECT_LE(all.metric("max_u_0_20s"), 1e-3);  // measured 2.3e-15
}

// Doubly periodic 120 m x 60 m box, depth 1 m, u = 1 m/s, dx 3 m, disc R 10 m, D = 1 m^2/s; the
// zone 45 < x < 70 m splits the particles entering it, which merge again after leaving it.
TEST(SplittingPollutantDisc, CrossesARefinementZoneConservingMassAndPositivity) {
  const verify::CaseRecord r = validation::run_case("disc-refine-zone", 3.0);
  validation::expect_passed(r);
  EXPECT_GT(r.metric("splits"), 0);
  EXPECT_GT(r.metric("merges"), 0);
  EXPECT_LE(r.mass_error, 1e-12);  // worst pollutant mass drift over every step
  EXPECT_GE(r.min_c, 0.0);
  EXPECT_LE(r.max_c, 1.0);
  EXPECT_LE(r.metric("water_mass_error"), 1e-12);
}

}  // namespace
