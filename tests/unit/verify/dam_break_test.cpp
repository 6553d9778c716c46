// Stoker and Ritter dam breaks against formulation §9.3 and the reference CSVs.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "sphflood/core/types.hpp"
#include "sphflood/verify/csv_table.hpp"
#include "sphflood/verify/dam_break.hpp"

namespace {

using sphflood::kGravity;
using sphflood::verify::CsvTable;
using sphflood::verify::RitterDamBreak;
using sphflood::verify::StokerDamBreak;
using sphflood::verify::StokerParameters;

std::string reference(const std::string& name) {
  return std::string(SPHFLOOD_TEST_DATA) + "/reference/" + name;
}

constexpr double kTime = 50.0;  // s, formulation §9.3 and the reference files

TEST(StokerDamBreak, MiddleStateAndWavePositionsOfFormulation) {
  const StokerDamBreak stoker;  // h_L = 10, h_R = 5, x0 = 1000 (formulation §9.3)
  // formulation §9.3 quotes 4-5 significant digits; the reference README 7.
  EXPECT_NEAR(stoker.h_middle(), 7.2692, 5e-5);
  EXPECT_NEAR(stoker.u_middle(), 2.9199, 5e-5);
  EXPECT_NEAR(stoker.shock_speed(), 9.3538, 5e-5);
  EXPECT_NEAR(stoker.h_middle(), 7.269204, 5e-7);
  EXPECT_NEAR(stoker.u_middle(), 2.919933, 5e-7);
  EXPECT_NEAR(stoker.rarefaction_head(kTime), 504.773, 5e-4);
  EXPECT_NEAR(stoker.rarefaction_tail(kTime), 723.768, 5e-4);
  EXPECT_NEAR(stoker.contact_position(kTime), 1145.997, 5e-4);
  EXPECT_NEAR(stoker.shock_position(kTime), 1467.69, 5e-3);
  EXPECT_NEAR(stoker.shock_position(kTime), 1467.688, 5e-4);
}

TEST(StokerDamBreak, MiddleStateSatisfiesJumpConditionsToRoundOff) {
  for (const double h_right : {0.001, 0.5, 5.0, 9.99}) {
    StokerParameters p;
    p.h_right = h_right;
    const StokerDamBreak stoker(p);
    const double h_m = stoker.h_middle(), u_m = stoker.u_middle(), s = stoker.shock_speed();
    // Rankine-Hugoniot across the bore into still water: mass and momentum.
    EXPECT_NEAR(s * (h_m - h_right), h_m * u_m, 1e-13 * h_m * u_m) << h_right;
    const double momentum_flux = h_m * u_m * u_m + 0.5 * kGravity * (h_m * h_m - h_right * h_right);
    EXPECT_NEAR(s * h_m * u_m, momentum_flux, 1e-12 * momentum_flux) << h_right;
    // Riemann invariant u + 2c through the rarefaction.
    EXPECT_NEAR(u_m + 2.0 * std::sqrt(kGravity * h_m), 2.0 * std::sqrt(kGravity * p.h_left), 1e-13)
        << h_right;
  }
}

TEST(StokerDamBreak, EdgeCasesAndBadParameters) {
  StokerParameters equal;
  equal.h_right = equal.h_left;
  const StokerDamBreak still(equal);
  EXPECT_EQ(still.h_middle(), equal.h_left);
  EXPECT_EQ(still.u_middle(), 0.0);
  EXPECT_EQ(still.state(1234.0, kTime).h, equal.h_left);

  StokerParameters dry;
  dry.h_right = 0.0;
  EXPECT_THROW(StokerDamBreak{dry}, std::invalid_argument);
  StokerParameters inverted;
  inverted.h_right = 12.0;
  EXPECT_THROW(StokerDamBreak{inverted}, std::invalid_argument);

  const StokerDamBreak stoker;
  EXPECT_EQ(stoker.state(999.0, 0.0).h, 10.0);
  EXPECT_EQ(stoker.state(1001.0, 0.0).h, 5.0);
}

TEST(StokerDamBreak, MatchesReferenceProfile) {
  const StokerDamBreak stoker;
  const auto table = CsvTable::read(reference("stoker_wet_t50.csv"));
  const auto& x = table.column("x");
  const auto& h = table.column("h");
  const auto& u = table.column("u");
  ASSERT_EQ(table.rows(), 2001u);
  double worst_h = 0.0, worst_u = 0.0;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    const auto state = stoker.state(x[i], kTime);
    worst_h = std::max(worst_h, std::abs(state.h - h[i]));
    worst_u = std::max(worst_u, std::abs(state.u - u[i]));
  }
  // Measured 4.95e-12 (h) and 4.34e-12 (u): the file's 12 significant digits (rounding <= 5e-12
  // for values below 10). The reference root was solved accurately, not with SWASHES' 1e-6
  // bisection (README: that one differs by 4.4e-7).
  EXPECT_LT(worst_h, 1e-11);
  EXPECT_LT(worst_u, 1e-11);
}

TEST(StokerDamBreak, TracerJumpsAtTheContact) {
  const StokerDamBreak stoker;  // C = 0.7 upstream, 0.5 downstream
  const auto table = CsvTable::read(reference("stoker_wet_t50_tracer.csv"));
  const auto& x = table.column("x");
  const auto& c = table.column("C");
  double worst = 0.0;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    worst = std::max(worst, std::abs(stoker.tracer(x[i], kTime) - c[i]));
  }
  EXPECT_EQ(worst, 0.0);  // measured 0: both sides write 0.7 and 0.5 exactly
  const double contact = stoker.contact_position(kTime);
  EXPECT_EQ(stoker.tracer(contact - 1e-9, kTime), 0.7);
  EXPECT_EQ(stoker.tracer(contact + 1e-9, kTime), 0.5);
  EXPECT_DOUBLE_EQ(stoker.tracer(contact, kTime), 0.6);
}

TEST(StokerDamBreak, ConservesMassAndGainsMomentumAtTheExactRate) {
  // Closed tank [0, 2000]: all waves stay inside at t = 50 s, so int h dx is the initial
  // 10 * 1000 + 5 * 1000, and int h u dx = g (h_L^2 - h_R^2) t / 2 (net hydrostatic thrust).
  // Midpoint rule on 0.001 m cells, limited by the cells cut by the bore and the fan's kinks:
  // measured 1.2e-8 (mass) and 9e-8 (momentum) relative.
  const StokerDamBreak stoker;
  double mass = 0.0, momentum = 0.0;
  const int cells = 2000000;
  const double dx = 2000.0 / cells;
  for (int k = 0; k < cells; ++k) {
    const auto state = stoker.state((k + 0.5) * dx, kTime);
    mass += state.h * dx;
    momentum += state.h * state.u * dx;
  }
  EXPECT_NEAR(mass, 15000.0, 1e-6 * 15000.0);
  EXPECT_NEAR(momentum, 0.5 * kGravity * (100.0 - 25.0) * kTime, 1e-6 * 18393.75);
}

TEST(RitterDamBreak, PositionsOfFormulation) {
  const RitterDamBreak ritter;
  EXPECT_NEAR(ritter.head_position(kTime), 504.773, 5e-4);
  EXPECT_NEAR(ritter.front_position(kTime), 1990.45, 5e-3);
  EXPECT_NEAR(ritter.front_position(kTime), 1990.454, 5e-4);
  // At the dam: h = 4 h_L / 9, u = 2 c_L / 3 (formulation §9.3).
  const auto at_dam = ritter.state(1000.0, kTime);
  EXPECT_NEAR(at_dam.h, 40.0 / 9.0, 1e-13);
  EXPECT_NEAR(at_dam.u, 6.603, 5e-4);
  EXPECT_EQ(ritter.state(1995.0, kTime).h, 0.0);
  EXPECT_EQ(ritter.tracer(1995.0, kTime), 0.0);
  EXPECT_EQ(ritter.tracer(1500.0, kTime), 0.7);
}

TEST(RitterDamBreak, MatchesReferenceProfile) {
  const RitterDamBreak ritter;
  const auto table = CsvTable::read(reference("ritter_dry_t50.csv"));
  const auto& x = table.column("x");
  const auto& h = table.column("h");
  const auto& u = table.column("u");
  double worst_h = 0.0, worst_u = 0.0;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    const auto state = ritter.state(x[i], kTime);
    worst_h = std::max(worst_h, std::abs(state.h - h[i]));
    worst_u = std::max(worst_u, std::abs(state.u - u[i]));
  }
  // Measured 4.99e-12 (h) and 4.57e-11 (u, which reaches 19.8 m/s: 12 significant digits round
  // to <= 5e-11 above 10).
  EXPECT_LT(worst_h, 1e-11);
  EXPECT_LT(worst_u, 1e-10);
}

}  // namespace
