// Dem: a georeferenced elevation grid with a validity mask (nodata is a mask, never an elevation).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sphflood/terrain/geo_reference.hpp"

namespace sphflood::terrain {

// Row-major grid, row 0 first as stored in the raster (north row for north-up rasters).
struct Dem {
  GeoReference geo;
  std::vector<double> elevation;    // m; meaningless where !valid
  std::vector<std::uint8_t> valid;  // 1 = elevation present, 0 = nodata / NaN / inf
  std::string source;               // file it was read from, for messages and the run record
  std::string reprojection_note;    // non-empty when the reader reprojected the source

  int width() const { return geo.width; }
  int height() const { return geo.height; }
  std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(geo.width) +
           static_cast<std::size_t>(col);
  }
  std::size_t cell_count() const { return elevation.size(); }
  std::size_t valid_count() const;
  double nodata_fraction() const;
  double cell_area() const { return geo.pixel_width() * geo.pixel_height(); }
  double valid_area() const { return static_cast<double>(valid_count()) * cell_area(); }
  // Minimum and maximum valid elevation; requires valid_count() > 0.
  std::pair<double, double> elevation_range() const;

  // Builds a DEM in memory from a function z(x, y) of local coordinates, for tests and
  // synthetic scenes: cell (col, row) centre at ((col + 0.5) dx, (height - row - 0.5) dx).
  template <class F>
  static Dem from_function(int width, int height, double dx, F&& z);
};

template <class F>
Dem Dem::from_function(int width, int height, double dx, F&& z) {
  Dem dem;
  dem.geo.width = width;
  dem.geo.height = height;
  dem.geo.geotransform = {0.0, dx, 0.0, height * dx, 0.0, -dx};
  dem.geo.set_origin_lower_left();
  dem.elevation.resize(static_cast<std::size_t>(width) * height);
  dem.valid.assign(dem.elevation.size(), 1);
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col) {
      const Vec2 p = dem.geo.cell_centre_local(col, row);
      dem.elevation[dem.index(col, row)] = z(p.x(), p.y());
    }
  dem.source = "<in memory>";
  return dem;
}

}  // namespace sphflood::terrain
