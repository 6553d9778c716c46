// GeoReference: a raster's geotransform and CRS plus the local origin the solver works relative to.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "sphflood/core/types.hpp"

namespace sphflood::terrain {

// Map coordinates are large (UTM northings ~1e7 m); the solver works in local coordinates
// relative to `origin` so that particle positions keep full precision. The origin is added back
// only when writing outputs [ANUGA's Geo_reference does the same].
//
// The geotransform follows GDAL: x = gt[0] + (col) gt[1] + (row) gt[2], y = gt[3] + col gt[4] +
// row gt[5] at the *corner* of a pixel. GDAL converts point-registered sources (GeoTIFF
// PixelIsPoint, ESRI ASCII xllcenter) to this corner convention when it reads them, so the centre of
// pixel (col, row) is always at gt[0] + (col + 0.5) gt[1]. `point_registered` only records what
// the source declared.
struct GeoReference {
  std::array<double, 6> geotransform{0.0, 1.0, 0.0, 0.0, 0.0, -1.0};
  int width = 0;   // columns
  int height = 0;  // rows
  std::string crs_wkt;        // empty: no CRS declared
  std::string crs_name;       // human-readable name
  std::optional<int> epsg;    // when the CRS has an EPSG identifier
  bool geographic = false;    // CRS in degrees
  bool point_registered = false;
  Vec2 origin{0.0, 0.0};      // map coordinates of local (0, 0)

  // Chooses the lower-left corner of the raster extent as the local origin.
  void set_origin_lower_left();

  double pixel_width() const;   // |gt[1]|, map units
  double pixel_height() const;  // |gt[5]|, map units
  bool rotated() const { return geotransform[2] != 0.0 || geotransform[4] != 0.0; }

  Vec2 cell_centre_map(int col, int row) const;
  Vec2 cell_centre_local(int col, int row) const { return cell_centre_map(col, row) - origin; }
  Vec2 to_map(const Vec2& local) const { return local + origin; }
  Vec2 to_local(const Vec2& map) const { return map - origin; }

  // Continuous pixel coordinates (col, row) of a local point; the centre of a pixel has
  // fractional part 0.5. Valid for non-rotated geotransforms.
  Vec2 pixel_of_local(const Vec2& local) const;

  // Map extent of the raster: min x, min y, max x, max y.
  std::array<double, 4> extent() const;
};

}  // namespace sphflood::terrain
