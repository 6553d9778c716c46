// Tests of the E1/E2/Einf norms, masks and profile interpolation on hand-made vectors.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "sphflood/verify/error_norms.hpp"

namespace {

using sphflood::verify::error_norms;
using sphflood::verify::interpolate_linear;
using sphflood::verify::mask_above;

TEST(ErrorNorms, HandComputedValues) {
  const std::vector<double> exact{1.0, -2.0, 3.0, 0.0};
  const std::vector<double> numerical{1.5, -2.0, 2.0, 0.5};
  const auto norms = error_norms(numerical, exact);
  // |errors| = 0.5, 0, 1, 0.5; sum |ex| = 6; sum ex^2 = 14; max |ex| = 3.
  EXPECT_DOUBLE_EQ(norms.e1, 2.0 / 6.0);
  EXPECT_DOUBLE_EQ(norms.e2, std::sqrt(1.5 / 14.0));
  EXPECT_DOUBLE_EQ(norms.einf, 1.0 / 3.0);
  EXPECT_DOUBLE_EQ(norms.max_abs, 1.0);
  EXPECT_EQ(norms.count, 4u);

  const auto same = error_norms(exact, exact);
  EXPECT_EQ(same.e1, 0.0);
  EXPECT_EQ(same.e2, 0.0);
  EXPECT_EQ(same.einf, 0.0);
}

TEST(ErrorNorms, MaskSelectsSamples) {
  const std::vector<double> depth{0.0, 0.5, 1.0, 0.0005};
  const std::vector<double> exact{9.0, 2.0, 4.0, 9.0};
  const std::vector<double> numerical{0.0, 3.0, 4.0, -7.0};
  const auto wet = mask_above(depth, 1e-3);
  EXPECT_EQ(wet, (std::vector<std::uint8_t>{0, 1, 1, 0}));
  const auto norms = error_norms(numerical, exact, wet);
  EXPECT_EQ(norms.count, 2u);
  EXPECT_DOUBLE_EQ(norms.e1, 1.0 / 6.0);
  EXPECT_DOUBLE_EQ(norms.e2, std::sqrt(1.0 / 20.0));
  EXPECT_DOUBLE_EQ(norms.einf, 1.0 / 4.0);
}

TEST(ErrorNorms, ZeroExactFieldAndBadInput) {
  const std::vector<double> zeros{0.0, 0.0};
  const std::vector<double> small{1e-12, -2e-12};
  const auto norms = error_norms(small, zeros);
  EXPECT_TRUE(std::isinf(norms.e1));
  EXPECT_DOUBLE_EQ(norms.max_abs, 2e-12);
  EXPECT_EQ(error_norms(zeros, zeros).e1, 0.0);

  const std::vector<double> with_nan{1.0, std::numeric_limits<double>::quiet_NaN()};
  const std::vector<double> ones{1.0, 1.0};
  EXPECT_TRUE(std::isnan(error_norms(with_nan, ones).einf));
  EXPECT_TRUE(std::isnan(error_norms(with_nan, ones).e1));
  // An empty comparison must not look like a perfect one.
  const std::vector<std::uint8_t> none{0, 0};
  EXPECT_TRUE(std::isnan(error_norms(ones, ones, none).e1));

  const std::vector<double> three{1.0, 2.0, 3.0};
  EXPECT_THROW(error_norms(three, ones), std::invalid_argument);
  const std::vector<std::uint8_t> short_mask{1};
  EXPECT_THROW(error_norms(ones, ones, short_mask), std::invalid_argument);
}

TEST(InterpolateLinear, InsideAtNodesAndClampedOutside) {
  const std::vector<double> xs{0.0, 1.0, 3.0};
  const std::vector<double> values{10.0, 20.0, 0.0};
  EXPECT_DOUBLE_EQ(interpolate_linear(xs, values, 0.25), 12.5);
  EXPECT_DOUBLE_EQ(interpolate_linear(xs, values, 1.0), 20.0);
  EXPECT_DOUBLE_EQ(interpolate_linear(xs, values, 2.5), 5.0);
  EXPECT_DOUBLE_EQ(interpolate_linear(xs, values, -4.0), 10.0);
  EXPECT_DOUBLE_EQ(interpolate_linear(xs, values, 7.0), 0.0);
  const std::vector<double> points{0.0, 0.5, 2.0, 3.0};
  EXPECT_EQ(interpolate_linear(xs, values, points), (std::vector<double>{10.0, 15.0, 10.0, 0.0}));

  const std::vector<double> unsorted{0.0, 2.0, 1.0};
  EXPECT_THROW(interpolate_linear(unsorted, values, 0.5), std::invalid_argument);
  const std::vector<double> repeated{0.0, 1.0, 1.0};
  EXPECT_THROW(interpolate_linear(repeated, values, 0.5), std::invalid_argument);
  const std::vector<double> two{0.0, 1.0};
  EXPECT_THROW(interpolate_linear(two, values, 0.5), std::invalid_argument);
  EXPECT_THROW(interpolate_linear(std::vector<double>{}, std::vector<double>{}, 0.5),
               std::invalid_argument);
}

TEST(InterpolateLinear, ReproducesALinearFunctionAndPairsWithNorms) {
  std::vector<double> xs, values;
  for (int i = 0; i <= 20; ++i) {
    xs.push_back(0.5 * i);
    values.push_back(3.0 - 0.25 * xs.back());
  }
  std::vector<double> points, exact;
  for (int i = 0; i < 37; ++i) {
    points.push_back(0.27 * i);
    exact.push_back(3.0 - 0.25 * points.back());
  }
  const auto norms = error_norms(interpolate_linear(xs, values, points), exact);
  EXPECT_LT(norms.einf, 1e-15);
}

}  // namespace
