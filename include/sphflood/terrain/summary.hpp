// What the tool sees in a DEM: size, CRS, extent, elevations, nodata, bed-slope statistics.
#pragma once

#include <cstddef>

#include "sphflood/terrain/bed.hpp"

namespace sphflood::terrain {

struct SlopeStatistics {
  double mean = 0.0, median = 0.0, p95 = 0.0, max = 0.0;  // |grad b|, m/m
  std::size_t samples = 0;
};

struct TerrainSummary {
  std::size_t cells = 0, valid_cells = 0;
  double nodata_fraction = 0.0;
  double valid_area_m2 = 0.0;
  double min_elevation = 0.0, max_elevation = 0.0;
  double min_manning = 0.0, max_manning = 0.0;
  SlopeStatistics slope;  // from the corrected bed gradient at every valid cell centre
};

TerrainSummary summarize(const Dem& dem, const BedSampler& sampler);

}  // namespace sphflood::terrain
