// Tests for the edit-distance suggestions used in error messages.
#include <gtest/gtest.h>

#include "sphflood/core/text.hpp"

using sphflood::text::edit_distance;
using sphflood::text::nearest;

TEST(EditDistance, CountsSingleEdits) {
  EXPECT_EQ(edit_distance("kappa", "kappa"), 0u);
  EXPECT_EQ(edit_distance("kapa", "kappa"), 1u);
  EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(edit_distance("", "abc"), 3u);
}

TEST(Nearest, SuggestsCloseKeyAndNothingForFarOnes) {
  const std::vector<std::string> keys{"bed.kappa", "bed.spacing_m", "dem.file"};
  EXPECT_EQ(nearest("bed.kapa", keys), "bed.kappa");
  EXPECT_EQ(nearest("dem.fiel", keys), "dem.file");
  EXPECT_EQ(nearest("zzzzzzzzzzzz", keys), "");
}
