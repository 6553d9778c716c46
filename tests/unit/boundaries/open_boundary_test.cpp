// Open boundaries: hydrograph parsing and interpolation, boundary geometry, Riemann-invariant buffer states.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "sphflood/boundaries/open_boundary.hpp"
#include "sphflood/core/error.hpp"

namespace {

using namespace sphflood;
using boundaries::buffer_state;
using boundaries::FlowRegime;
using boundaries::ImposedState;
using boundaries::InteriorState;
using boundaries::OpenBoundary;
using boundaries::OpenBoundaryKind;
using boundaries::SubcriticalInvariant;
using boundaries::TimeSeries;

// The message of the InputError that `f` throws ("" if none).
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TimeSeries, ConstantAnswersAtAnyTime) {
  const auto s = TimeSeries::constant(2.5);
  EXPECT_TRUE(s.is_constant());
  EXPECT_EQ(s.at(-1e9), 2.5);
  EXPECT_EQ(s.at(1e9), 2.5);
  EXPECT_DOUBLE_EQ(s.integral(10.0, 30.0), 50.0);
  EXPECT_NO_THROW(s.check_covers(0.0, 1e12));
  EXPECT_THROW(TimeSeries::constant(NAN), InputError);
}

TEST(TimeSeries, InterpolatesLinearlyAndHitsTheRows) {
  const auto s = TimeSeries::table({0.0, 10.0, 30.0}, {1.0, 3.0, -1.0}, "q.csv");
  EXPECT_EQ(s.at(0.0), 1.0);
  EXPECT_EQ(s.at(10.0), 3.0);
  EXPECT_EQ(s.at(30.0), -1.0);  // the last row itself is inside
  EXPECT_DOUBLE_EQ(s.at(5.0), 2.0);
  EXPECT_DOUBLE_EQ(s.at(20.0), 1.0);
  EXPECT_DOUBLE_EQ(s.minimum(0.0, 30.0), -1.0);
  EXPECT_DOUBLE_EQ(s.minimum(0.0, 20.0), 1.0);
  EXPECT_DOUBLE_EQ(s.minimum(2.0, 8.0), 1.4);
}

TEST(TimeSeries, IntegralIsExactForThePiecewiseLinearSeries) {
  const auto s = TimeSeries::table({0.0, 10.0, 30.0}, {1.0, 3.0, -1.0}, "q.csv");
  // Trapezoids: (1 + 3)/2 10 + (3 - 1)/2 20 = 20 + 20.
  EXPECT_DOUBLE_EQ(s.integral(0.0, 30.0), 40.0);
  // [5, 20]: values 2, 3, 1 -> (2 + 3)/2 5 + (3 + 1)/2 10.
  EXPECT_DOUBLE_EQ(s.integral(5.0, 20.0), 32.5);
  EXPECT_DOUBLE_EQ(s.integral(12.0, 12.0), 0.0);
  // Additive over any split.
  EXPECT_NEAR(s.integral(0.0, 7.3) + s.integral(7.3, 30.0), 40.0, 1e-13);
}

TEST(TimeSeries, RefusesTimesOutsideTheTable) {
  const auto s = TimeSeries::table({0.0, 100.0}, {1.0, 2.0}, "hydrograph.csv");
  const std::string m = input_error([&] { s.at(100.5); });
  EXPECT_NE(m.find("hydrograph.csv"), std::string::npos) << m;
  EXPECT_NE(m.find("extend the series"), std::string::npos) << m;
  EXPECT_THROW(s.at(-1.0), InputError);
  EXPECT_THROW(s.check_covers(0.0, 200.0), InputError);
  EXPECT_NO_THROW(s.check_covers(0.0, 100.0));
  EXPECT_THROW(s.integral(50.0, 150.0), InputError);
  EXPECT_THROW(s.integral(50.0, 40.0), InputError);
}

TEST(TimeSeries, TableIsValidated) {
  EXPECT_NE(input_error([] { TimeSeries::table({0.0}, {1.0}, "a"); }).find("at least two rows"), std::string::npos);
  EXPECT_NE(input_error([] { TimeSeries::table({0.0, 1.0}, {1.0}, "a"); }).find("2 times but 1 values"),
            std::string::npos);
  EXPECT_NE(input_error([] { TimeSeries::table({0.0, 2.0, 2.0}, {1.0, 1.0, 1.0}, "a"); }).find("row 3"),
            std::string::npos);
  EXPECT_NE(input_error([] { TimeSeries::table({0.0, 1.0}, {1.0, INFINITY}, "a"); }).find("not finite"),
            std::string::npos);
}

TEST(TimeSeries, ParsesCsvWithHeaderCommentsAndCrlf) {
  const auto s = TimeSeries::parse_csv("# inflow hydrograph, m3/s\r\ntime_s, discharge_m3s\r\n\r\n0, 10\r\n 60 ,20\r\n"
                                       "# a comment between rows\n120,+1.5e1\n",
                                       "inline");
  EXPECT_FALSE(s.is_constant());
  EXPECT_EQ(s.start_time(), 0.0);
  EXPECT_EQ(s.end_time(), 120.0);
  EXPECT_DOUBLE_EQ(s.at(30.0), 15.0);
  EXPECT_DOUBLE_EQ(s.at(120.0), 15.0);
  EXPECT_EQ(s.name(), "inline");
}

TEST(TimeSeries, CsvErrorsNameTheLine) {
  std::string m = input_error([] { TimeSeries::parse_csv("t,q\n0,1\n10,x\n", "h.csv"); });
  EXPECT_NE(m.find("h.csv line 3"), std::string::npos) << m;
  m = input_error([] { TimeSeries::parse_csv("t,q\n0,1,2\n10,3\n", "h.csv"); });
  EXPECT_NE(m.find("line 2"), std::string::npos) << m;
  m = input_error([] { TimeSeries::parse_csv("t,q\n0,1\n", "h.csv"); });
  EXPECT_NE(m.find("at least two rows"), std::string::npos) << m;
  m = input_error([] { TimeSeries::parse_csv("\n# nothing\n", "h.csv"); });
  EXPECT_NE(m.find("empty"), std::string::npos) << m;
  m = input_error([] { TimeSeries::parse_csv("t,q\n0,1\n0,2\n", "h.csv"); });
  EXPECT_NE(m.find("increase strictly"), std::string::npos) << m;
}

TEST(TimeSeries, ReadsAFile) {
  const auto path = std::filesystem::temp_directory_path() / "sphflood_open_boundary_series.csv";
  {
    std::ofstream out(path);
    out << "time_s,depth_m\n0,1\n3600,2\n";
  }
  const auto s = TimeSeries::read_csv(path);
  EXPECT_DOUBLE_EQ(s.at(1800.0), 1.5);
  std::filesystem::remove(path);
  EXPECT_NE(input_error([&] { TimeSeries::read_csv(path); }).find("cannot read"), std::string::npos);
}

// ---------------------------------------------------------------------------------------------
// Buffer states [formulation §4.2]

double invariant(double d, double u) { return u - 2.0 * std::sqrt(kGravity * d); }

ImposedState velocity_bc(double u, double d = NAN) {
  ImposedState s;
  s.velocity = u;
  s.depth = d;
  return s;
}

TEST(BufferState, UniformSubcriticalInflowIsReproduced) {
  // The seed's 1-D channel: d = 1 m, u = 2 m/s, Fr = 0.64.
  const auto s = buffer_state(velocity_bc(2.0, 1.0), InteriorState{1.0, 2.0, 0.0});
  EXPECT_EQ(s.regime, FlowRegime::kSubcritical);
  EXPECT_NEAR(s.froude, 2.0 / std::sqrt(kGravity), 1e-15);
  EXPECT_NEAR(s.depth, 1.0, 1e-15);
  EXPECT_EQ(s.u_n, 2.0);
  EXPECT_EQ(s.u_t, 0.0);
}

TEST(BufferState, SubcriticalStatesKeepTheOutgoingInvariant) {
  const InteriorState in{1.3, 0.4, 0.2};
  const double r = invariant(in.depth, in.u_n);
  // Velocity imposed.
  auto s = buffer_state(velocity_bc(1.1), in);
  EXPECT_EQ(s.regime, FlowRegime::kSubcritical);
  EXPECT_NEAR(invariant(s.depth, s.u_n), r, 1e-13);
  EXPECT_EQ(s.u_n, 1.1);
  // Discharge imposed: d u = q and the invariant.
  ImposedState q;
  q.unit_discharge = 2.0;
  s = buffer_state(q, in);
  EXPECT_EQ(s.regime, FlowRegime::kSubcritical);
  EXPECT_NEAR(s.depth * s.u_n, 2.0, 1e-13);
  EXPECT_NEAR(invariant(s.depth, s.u_n), r, 1e-12);
  EXPECT_LT(s.u_n, std::sqrt(kGravity * s.depth));
  // Depth imposed (an outflow or a wave maker): the tangential velocity is extrapolated.
  ImposedState d;
  d.depth = 1.1;
  s = buffer_state(d, in);
  EXPECT_EQ(s.depth, 1.1);
  EXPECT_NEAR(invariant(s.depth, s.u_n), r, 1e-13);
  EXPECT_EQ(s.u_t, 0.2);
  // Nothing imposed: zero gradient.
  s = buffer_state(ImposedState{}, in);
  EXPECT_EQ(s.depth, 1.3);
  EXPECT_EQ(s.u_n, 0.4);
  EXPECT_EQ(s.u_t, 0.2);
}

TEST(BufferState, SupercriticalInflowImposesBothAndOutflowNothing) {
  // Fr = 3 inflow: d = 0.5 m, u = 3 sqrt(g 0.5); the interior does not matter.
  const double u = 3.0 * std::sqrt(kGravity * 0.5);
  auto s = buffer_state(velocity_bc(u, 0.5), InteriorState{2.0, 0.0, 0.3});
  EXPECT_EQ(s.regime, FlowRegime::kSupercritical);
  EXPECT_NEAR(s.froude, 3.0, 1e-14);
  EXPECT_EQ(s.depth, 0.5);
  EXPECT_EQ(s.u_n, u);
  EXPECT_EQ(s.u_t, 0.0);
  ImposedState q;
  q.unit_discharge = 0.5 * u;
  q.depth = 0.5;
  s = buffer_state(q, InteriorState{2.0, 0.0, 0.0});
  EXPECT_EQ(s.regime, FlowRegime::kSupercritical);
  EXPECT_NEAR(s.u_n, u, 1e-14);
  // Supercritical outflow (u_n < -c with the inward normal), a depth given or not.
  ImposedState d;
  d.depth = 1.0;
  s = buffer_state(d, InteriorState{0.1, -3.0, 0.1});
  EXPECT_EQ(s.regime, FlowRegime::kSupercritical);
  EXPECT_EQ(s.depth, 0.1);
  EXPECT_EQ(s.u_n, -3.0);
  EXPECT_EQ(s.u_t, 0.1);
}

// Formulation §4.2 and §10.6: SWE-SPHysics and PySPH keep u + 2c instead of u - 2c at a
// subcritical inflow. A piston (the inflow) pushing u_p into still water of depth d_0 makes a
// simple compression wave whose state at the piston is c = c_0 + u_p / 2 (the 1-D SWE
// characteristic u - 2c = -2 c_0 from the still water): the depth at the boundary rises. The
// correct invariant gives exactly that; the original sign lowers the depth as it pushes water in.
TEST(BufferState, CorrectSubcriticalInvariantAgainstTheOriginalCode) {
  const double d0 = 1.0, c0 = std::sqrt(kGravity * d0), u_p = 0.5;
  const InteriorState still{d0, 0.0, 0.0};
  const auto right = buffer_state(velocity_bc(u_p, d0), still, SubcriticalInvariant::kCharacteristic);
  const auto wrong = buffer_state(velocity_bc(u_p, d0), still, SubcriticalInvariant::kOriginalCode);
  const double c_exact = c0 + 0.5 * u_p;
  EXPECT_NEAR(right.depth, c_exact * c_exact / kGravity, 1e-14);  // 1.1659 m
  EXPECT_GT(right.depth, d0);
  EXPECT_LT(wrong.depth, d0);  // 0.8554 m: pushing water in would draw the surface down
  // sqrt(d) = sqrt(d0) +- u_p / (2 sqrt g): d_right - d_wrong = 2 u_p sqrt(d0 / g) = 0.319 m.
  EXPECT_NEAR(right.depth - wrong.depth, 2.0 * u_p * std::sqrt(d0 / kGravity), 1e-14);
  // For a uniform inflow (interior velocity equal to the imposed one) the two agree, which is
  // why the steady cases of the original papers never showed the mistake.
  const auto a = buffer_state(velocity_bc(2.0, 1.0), InteriorState{1.0, 2.0, 0.0}, SubcriticalInvariant::kCharacteristic);
  const auto b = buffer_state(velocity_bc(2.0, 1.0), InteriorState{1.0, 2.0, 0.0}, SubcriticalInvariant::kOriginalCode);
  EXPECT_EQ(a.depth, b.depth);
}

TEST(BufferState, DepthStaysPositive) {
  // An inflow of 0.5 c imposed against an interior running at 3 c: sqrt(d) = sqrt(d_I) (1 - 2.5 / 2)
  // has no non-negative root; the depth is held at the floor.
  const double c = std::sqrt(kGravity);
  const auto s = buffer_state(velocity_bc(0.5 * c), InteriorState{1.0, 3.0 * c, 0.0}, SubcriticalInvariant::kCharacteristic, 1e-6);
  EXPECT_EQ(s.regime, FlowRegime::kSubcritical);
  EXPECT_NEAR(s.depth, 1e-6, 1e-18);
}

// ---------------------------------------------------------------------------------------------
// Geometry and data

TEST(OpenBoundary, PointIn1dHasTheInwardNormalAndUnitWidth) {
  const auto left = OpenBoundary::point_1d(0.0, +1);
  EXPECT_NEAR(left.normal().x(), 1.0, 1e-15);
  EXPECT_NEAR(left.normal().y(), 0.0, 1e-15);
  EXPECT_EQ(left.length(), 1.0);
  EXPECT_TRUE(left.in_buffer(Vec2(-0.5, 7.0), 2.0, 1));   // y does not matter in 1-D
  EXPECT_FALSE(left.in_buffer(Vec2(0.5, 0.0), 2.0, 1));
  EXPECT_FALSE(left.in_buffer(Vec2(-2.5, 0.0), 2.0, 1));
  const auto right = OpenBoundary::point_1d(100.0, -1);
  EXPECT_NEAR(right.normal().x(), -1.0, 1e-15);
  EXPECT_TRUE(right.in_buffer(Vec2(101.0, 0.0), 2.0, 1));
  EXPECT_NEAR(right.local(Vec2(90.0, 0.0)).x(), 10.0, 1e-13);
}

TEST(OpenBoundary, SegmentFrameIn2d) {
  OpenBoundary b;
  b.start = Vec2(0.0, 0.0);
  b.end = Vec2(0.0, 400.0);  // domain on the left of start -> end: x < 0
  EXPECT_NEAR(b.normal().x(), -1.0, 1e-15);
  const Vec2 p = b.local(Vec2(-3.0, 100.0));
  EXPECT_NEAR(p.x(), 3.0, 1e-13);
  EXPECT_NEAR(p.y(), 100.0, 1e-13);
  EXPECT_TRUE(b.in_buffer(Vec2(1.0, 100.0), 2.0, 2));
  EXPECT_FALSE(b.in_buffer(Vec2(1.0, 401.0), 2.0, 2));  // beyond the line's end
  const Vec2 g = b.global(-1.5, 20.0);
  EXPECT_NEAR(g.x(), 1.5, 1e-13);
  EXPECT_NEAR(g.y(), 20.0, 1e-13);
}

TEST(OpenBoundary, DischargeTotalOrPerWidth) {
  OpenBoundary b;
  b.start = Vec2(0.0, 400.0);
  b.end = Vec2(0.0, 0.0);
  b.discharge = TimeSeries::table({0.0, 100.0}, {800.0, 1600.0}, "Q");
  EXPECT_DOUBLE_EQ(b.imposed(50.0).unit_discharge, 3.0);   // 1200 m^3/s over 400 m
  EXPECT_DOUBLE_EQ(b.imposed_volume(0.0, 100.0), 120000.0);
  b.discharge_unit = boundaries::DischargeUnit::kPerWidth;
  EXPECT_DOUBLE_EQ(b.imposed(50.0).unit_discharge, 1200.0);
  EXPECT_DOUBLE_EQ(b.imposed_volume(0.0, 100.0), 120000.0 * 400.0);
  EXPECT_TRUE(std::isnan(b.imposed(0.0).depth));
  EXPECT_TRUE(std::isnan(b.imposed(0.0).velocity));
}

TEST(OpenBoundary, ValidateRefusesBadCombinations) {
  auto b = OpenBoundary::point_1d(0.0, 1);
  b.name = "upstream";
  std::string m = input_error([&] { b.validate(0.0, 10.0); });
  EXPECT_NE(m.find("upstream"), std::string::npos) << m;
  EXPECT_NE(m.find("velocity or a discharge"), std::string::npos) << m;
  b.velocity = TimeSeries::constant(2.0);
  EXPECT_NO_THROW(b.validate(0.0, 10.0));
  b.discharge = TimeSeries::constant(2.0);
  EXPECT_NE(input_error([&] { b.validate(0.0, 10.0); }).find("not both"), std::string::npos);
  b.velocity.reset();
  b.discharge = TimeSeries::table({0.0, 5.0}, {1.0, 1.0}, "q.csv");
  m = input_error([&] { b.validate(0.0, 10.0); });
  EXPECT_NE(m.find("q.csv"), std::string::npos) << m;
  b.discharge = TimeSeries::constant(1.0);
  b.concentration = TimeSeries::table({0.0, 10.0}, {1.0, -0.1}, "c.csv");
  EXPECT_NE(input_error([&] { b.validate(0.0, 10.0); }).find("concentration"), std::string::npos);
  b.concentration = TimeSeries::constant(1.0);
  b.depth = TimeSeries::constant(-1.0);
  EXPECT_NE(input_error([&] { b.validate(0.0, 10.0); }).find("depth must not be negative"), std::string::npos);
  b.depth.reset();
  EXPECT_NO_THROW(b.validate(0.0, 10.0));
  b.kind = OpenBoundaryKind::kOutflow;
  EXPECT_NE(input_error([&] { b.validate(0.0, 10.0); }).find("only be imposed on an inflow"), std::string::npos);
  b.discharge.reset();
  EXPECT_NO_THROW(b.validate(0.0, 10.0));  // a free outflow: nothing imposed
  b.layers = 0;
  EXPECT_THROW(b.validate(0.0, 10.0), InputError);
  b.layers = 2;
  b.end = b.start;
  EXPECT_NE(input_error([&] { b.validate(0.0, 10.0); }).find("no length"), std::string::npos);
}

TEST(OpenBoundary, KindNames) {
  EXPECT_EQ(boundaries::open_boundary_kind_from_name("inflow"), OpenBoundaryKind::kInflow);
  EXPECT_EQ(boundaries::to_string(OpenBoundaryKind::kOutflow), "outflow");
  EXPECT_THROW(boundaries::open_boundary_kind_from_name("inlet"), InputError);
  EXPECT_EQ(boundaries::to_string(FlowRegime::kSupercritical), "supercritical");
}

}  // namespace
