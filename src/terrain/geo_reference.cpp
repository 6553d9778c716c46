// GeoReference: pixel-centre rules and local/map coordinate conversion.
#include "sphflood/terrain/geo_reference.hpp"

#include <algorithm>
#include <cmath>

namespace sphflood::terrain {

void GeoReference::set_origin_lower_left() {
  const auto e = extent();
  origin = Vec2(e[0], e[1]);
}

double GeoReference::pixel_width() const { return std::abs(geotransform[1]); }
double GeoReference::pixel_height() const { return std::abs(geotransform[5]); }

Vec2 GeoReference::cell_centre_map(int col, int row) const {
  const auto& gt = geotransform;
  const double c = col + 0.5;
  const double r = row + 0.5;
  return Vec2(gt[0] + c * gt[1] + r * gt[2], gt[3] + c * gt[4] + r * gt[5]);
}

Vec2 GeoReference::pixel_of_local(const Vec2& local) const {
  const Vec2 map = to_map(local);
  return Vec2((map.x() - geotransform[0]) / geotransform[1],
              (map.y() - geotransform[3]) / geotransform[5]);
}

std::array<double, 4> GeoReference::extent() const {
  const auto& gt = geotransform;
  double min_x = gt[0], max_x = gt[0], min_y = gt[3], max_y = gt[3];
  for (int corner = 1; corner < 4; ++corner) {
    const double c = (corner & 1) ? width : 0;
    const double r = (corner & 2) ? height : 0;
    const double x = gt[0] + c * gt[1] + r * gt[2];
    const double y = gt[3] + c * gt[4] + r * gt[5];
    min_x = std::min(min_x, x);
    max_x = std::max(max_x, x);
    min_y = std::min(min_y, y);
    max_y = std::max(max_y, y);
  }
  return {min_x, min_y, max_x, max_y};
}

}  // namespace sphflood::terrain
