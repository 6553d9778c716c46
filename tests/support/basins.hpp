// DEMs made from formulas in memory for the water set-up tests (no GDAL): the flat-bottomed
// basin inside a rim that the level fill and the seeding fill.
#pragma once

#include "sphflood/terrain/dem.hpp"

namespace sphflood::testing {

// 40 x 30 cells of 10 m (local x 0..400, y 0..300): a flat-bottomed basin at 90 m over
// x in (50, 350), y in (50, 250) (cols 5..34, rows 5..24: 30 x 20 = 600 cells) inside a 120 m rim.
inline terrain::Dem basin_dem() {
  return terrain::Dem::from_function(40, 30, 10.0, [](double x, double y) {
    return (x > 50 && x < 350 && y > 50 && y < 250) ? 90.0 : 120.0;
  });
}

}  // namespace sphflood::testing
