// PeriodicBox: validation and the wrap of positions into [lo, hi).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "sphflood/boundaries/periodic.hpp"
#include "sphflood/core/error.hpp"

namespace {

using namespace sphflood;
using boundaries::PeriodicBox;

PeriodicBox box_xy() {
  PeriodicBox b;
  b.x = b.y = true;
  b.x_lo = -2.0, b.x_hi = 8.0;  // L_x = 10
  b.y_lo = 1.0, b.y_hi = 4.0;   // L_y = 3
  return b;
}

TEST(PeriodicBox, ValidatesEnabledAxesOnly) {
  PeriodicBox b;
  EXPECT_NO_THROW(b.validate());  // nothing periodic: the zero defaults are never used
  b.x = true;
  EXPECT_THROW(b.validate(), InputError);  // x_hi == x_lo
  b.x_lo = 1.0, b.x_hi = 0.0;
  EXPECT_THROW(b.validate(), InputError);  // reversed
  b.x_hi = std::numeric_limits<double>::infinity();
  EXPECT_THROW(b.validate(), InputError);  // no finite period
  b.x_hi = 3.0;
  EXPECT_NO_THROW(b.validate());
  EXPECT_DOUBLE_EQ(b.length_x(), 2.0);
  b.y = true;  // y still 0, 0
  EXPECT_THROW(b.validate(), InputError);
  b.y_hi = 1.0;
  EXPECT_NO_THROW(b.validate());
}

TEST(PeriodicBox, WrapMapsIntoHalfOpenBoxAndLeavesInsideUntouched) {
  const PeriodicBox b = box_xy();
  particles::FluidParticles f;
  // x: inside, just left, just right, exactly on hi, several periods away; y likewise.
  const double xs[] = {0.3, -2.5, 8.25, 8.0, 37.0, -2.0};
  const double ys[] = {1.5, 0.25, 4.5, 4.0, -7.5, 1.0};
  const double xw[] = {0.3, 7.5, -1.75, -2.0, 7.0, -2.0};
  const double yw[] = {1.5, 3.25, 1.5, 1.0, 1.5, 1.0};
  for (int k = 0; k < 6; ++k) {
    f.add(xs[k], ys[k], 1.0, 1000.0, 0.1);
    f.u[k] = 3.0 + k;
  }
  f.add(100.0, 100.0, 1.0, 1000.0, 0.1);  // row 6: a ghost row, beyond n_fluid, not wrapped
  boundaries::wrap(b, f, 6, 2);
  for (int k = 0; k < 6; ++k) {
    EXPECT_NEAR(f.x[k], xw[k], 1e-12) << k;
    EXPECT_NEAR(f.y[k], yw[k], 1e-12) << k;
    EXPECT_GE(f.x[k], b.x_lo);
    EXPECT_LT(f.x[k], b.x_hi);
    EXPECT_GE(f.y[k], b.y_lo);
    EXPECT_LT(f.y[k], b.y_hi);
    EXPECT_EQ(f.u[k], 3.0 + k);  // velocities are unchanged
  }
  EXPECT_EQ(f.x[0], 0.3);  // inside: bit for bit
  EXPECT_EQ(f.x[6], 100.0);
  EXPECT_EQ(f.y[6], 100.0);
}

TEST(PeriodicBox, WrapOfAnUlpBelowLoStaysBelowHi) {
  // lo - tiny + L rounds to hi, which is outside [lo, hi); it must land on lo.
  PeriodicBox b;
  b.x = true;
  b.x_lo = 0.0, b.x_hi = 20.0;
  particles::FluidParticles f;
  f.add(-1e-17, 0.0, 1.0, 1000.0, 0.1);
  f.add(std::nextafter(20.0, 30.0), 0.0, 1.0, 1000.0, 0.1);
  boundaries::wrap(b, f, f.size(), 1);
  for (std::size_t i = 0; i < f.size(); ++i) {
    EXPECT_GE(f.x[i], 0.0) << i;
    EXPECT_LT(f.x[i], 20.0) << i;
    EXPECT_NEAR(f.x[i], 0.0, 1e-14) << i;
  }
}

TEST(PeriodicBox, OneDimensionalWrapIgnoresY) {
  PeriodicBox b = box_xy();
  particles::FluidParticles f;
  f.add(9.0, 50.0, 1.0, 1000.0, 0.1);
  boundaries::wrap(b, f, 1, 1);
  EXPECT_NEAR(f.x[0], -1.0, 1e-12);
  EXPECT_EQ(f.y[0], 50.0);
}

}  // namespace
