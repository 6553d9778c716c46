// Terrain statistics for `sphflood info`, using the same bed sampler as the solver.
#include "sphflood/terrain/summary.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace sphflood::terrain {

TerrainSummary summarize(const Dem& dem, const BedSampler& sampler) {
  TerrainSummary s;
  s.cells = dem.cell_count();
  s.valid_cells = dem.valid_count();
  s.nodata_fraction = dem.nodata_fraction();
  s.valid_area_m2 = dem.valid_area();
  if (s.valid_cells > 0) std::tie(s.min_elevation, s.max_elevation) = dem.elevation_range();

  const BedParticles& bed = sampler.particles();
  std::vector<double> slopes;
  slopes.reserve(s.valid_cells);
  s.min_manning = std::numeric_limits<double>::infinity();
  s.max_manning = -s.min_manning;
  for (int row = 0; row < dem.height(); ++row)
    for (int col = 0; col < dem.width(); ++col) {
      if (!bed.valid(col, row)) continue;
      s.min_manning = std::min(s.min_manning, bed.manning(col, row));
      s.max_manning = std::max(s.max_manning, bed.manning(col, row));
      const BedSample b = sampler.sample(bed.position(col, row));
      if (b.order >= 1) slopes.push_back(b.gradient.norm());
    }
  if (slopes.empty()) return s;
  std::sort(slopes.begin(), slopes.end());
  s.slope.samples = slopes.size();
  double sum = 0.0;
  for (double v : slopes) sum += v;
  s.slope.mean = sum / static_cast<double>(slopes.size());
  const auto quantile = [&](double q) {
    const double pos = q * static_cast<double>(slopes.size() - 1);
    const std::size_t k = static_cast<std::size_t>(pos);
    const double f = pos - static_cast<double>(k);
    return k + 1 < slopes.size() ? slopes[k] * (1 - f) + slopes[k + 1] * f : slopes[k];
  };
  s.slope.median = quantile(0.5);
  s.slope.p95 = quantile(0.95);
  s.slope.max = slopes.back();
  return s;
}

}  // namespace sphflood::terrain
