// Dem statistics over valid cells.
#include "sphflood/terrain/dem.hpp"

#include <algorithm>
#include <limits>
#include <numeric>

namespace sphflood::terrain {

std::size_t Dem::valid_count() const {
  return static_cast<std::size_t>(std::count(valid.begin(), valid.end(), std::uint8_t{1}));
}

double Dem::nodata_fraction() const {
  if (valid.empty()) return 1.0;
  return 1.0 - static_cast<double>(valid_count()) / static_cast<double>(valid.size());
}

std::pair<double, double> Dem::elevation_range() const {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -lo;
  for (std::size_t k = 0; k < elevation.size(); ++k) {
    if (!valid[k]) continue;
    lo = std::min(lo, elevation[k]);
    hi = std::max(hi, elevation[k]);
  }
  return {lo, hi};
}

}  // namespace sphflood::terrain
