// The time tag of the per-output file names: today's form for whole seconds, decimals otherwise.
#include "sphflood/io/time_tag.hpp"

#include <gtest/gtest.h>

#include <set>

namespace {
using sphflood::io::TimeTag;

TEST(TimeTag, WholeSecondsKeepTheSixDigitForm) {
  const TimeTag tag(20.0, 600.0);
  EXPECT_EQ(tag.decimals(), 0);
  EXPECT_EQ(tag(0.0), "t000000");
  EXPECT_EQ(tag(400.0), "t000400");
  EXPECT_EQ(tag(1234567.0), "t1234567");
}

TEST(TimeTag, HalfSecondsGetMilliseconds) {
  const TimeTag tag(0.5, 10.0);
  EXPECT_EQ(tag.decimals(), 3);
  EXPECT_EQ(tag(1.5), "t000001.500");
  EXPECT_EQ(tag(0.0), "t000000.000");
  EXPECT_EQ(tag(10.0), "t000010.000");
}

TEST(TimeTag, ADurationOffTheIntervalNeedsItsDecimalsToo) {
  EXPECT_EQ(TimeTag(5.0, 12.25).decimals(), 3);
  EXPECT_EQ(TimeTag(1e-4, 1.0).decimals(), 6);
  EXPECT_EQ(TimeTag(2.5e-7, 1e-3).decimals(), 9);
}

TEST(TimeTag, TimesWithNoExactDecimalsStillGetDistinctNames) {
  const double every = 1.0 / 3.0;
  const TimeTag tag(every, 10.0);
  EXPECT_EQ(tag.decimals(), 3);
  std::set<std::string> names;
  for (int k = 0; k <= 30; ++k) names.insert(tag(k * every));
  EXPECT_EQ(names.size(), 31u);
  EXPECT_EQ(tag(every), "t000000.333");
}

TEST(TimeTag, RoundingOfMultiplesDoesNotAddDecimals) {
  const TimeTag tag(0.1, 3.0);  // 3 * 0.1 = 0.30000000000000004
  EXPECT_EQ(tag.decimals(), 3);
  EXPECT_EQ(tag(3 * 0.1), "t000000.300");
}

}  // namespace
