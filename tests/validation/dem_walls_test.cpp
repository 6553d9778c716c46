// Validation: the DEM's outer edge and its nodata cells act as walls (MVBP along traced faces).
#include <gtest/gtest.h>

#include "case_run.hpp"

namespace {

using namespace sphflood;

TEST(DemWalls, DamBreakStaysInsideValidCells) {
  // 40 x 30 cells of 1 m, a 6 x 4 nodata building; 2 | 0.5 m dam break; particles at 0.5 m.
  const verify::CaseRecord r = validation::run_case("dem-walls-2d", 0.5);
  validation::expect_passed(r);
  EXPECT_EQ(r.metric("outside_valid_cells"), 0.0);
  EXPECT_EQ(static_cast<double>(r.particles), r.metric("particles_initial"));
  EXPECT_LE(r.mass_error, 1e-12);
}

}  // namespace
