// Source masks with GDAL: open, CRS and overlap checks, nearest resampling onto the DEM grid.
#include "sphflood/io/source_mask.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/io/gdal_session.hpp"
#include "raster_input.hpp"

namespace sphflood::io {
namespace {

namespace fs = std::filesystem;
using terrain::GeoReference;

using detail::DatasetPtr;
using detail::extent_text;
using detail::quoted;

constexpr const char* kWhat = "source mask";

// The mask's extent in the DEM's CRS (edges densified, so a curved image of a reprojected
// rectangle is bounded); InputError when PROJ cannot relate the two CRSs.
std::array<double, 4> extent_in_dem_crs(const GeoReference& mask, const GeoReference& dem,
                                        const fs::path& path) {
  const auto e = mask.extent();
  if (mask.crs_wkt.empty() || dem.crs_wkt.empty()) return e;
  OGRSpatialReference from, to;
  from.importFromWkt(mask.crs_wkt.c_str());
  to.importFromWkt(dem.crs_wkt.c_str());
  if (from.IsSame(&to)) return e;
  from.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  to.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  const std::string fix =
      "; reproject the mask to the DEM's CRS, e.g. gdalwarp -t_srs " +
      (dem.epsg ? "EPSG:" + std::to_string(*dem.epsg) : std::string("<DEM CRS>")) +
      " -r near mask.tif mask_dem.tif";
  detail::GdalErrorCapture capture;
  std::unique_ptr<OGRCoordinateTransformation> transform(
      OGRCreateCoordinateTransformation(&from, &to));
  if (!transform)
    throw InputError("source mask " + quoted(path) + ": its CRS (" + mask.crs_name +
                     ") cannot be transformed to the DEM's (" + dem.crs_name + ")" +
                     (capture.last_message().empty() ? "" : ": " + capture.last_message()) + fix);
  constexpr int kSteps = 20;
  std::vector<double> xs, ys;
  for (int k = 0; k <= kSteps; ++k) {
    const double s = static_cast<double>(k) / kSteps;
    const double x = e[0] + s * (e[2] - e[0]);
    const double y = e[1] + s * (e[3] - e[1]);
    xs.insert(xs.end(), {x, x, e[0], e[2]});
    ys.insert(ys.end(), {e[1], e[3], y, y});
  }
  std::vector<int> ok(xs.size(), 0);
  transform->Transform(xs.size(), xs.data(), ys.data(), nullptr, ok.data());
  std::array<double, 4> out{INFINITY, INFINITY, -INFINITY, -INFINITY};
  for (std::size_t k = 0; k < xs.size(); ++k) {
    if (!ok[k] || !std::isfinite(xs[k]) || !std::isfinite(ys[k])) continue;
    out = {std::min(out[0], xs[k]), std::min(out[1], ys[k]), std::max(out[2], xs[k]),
           std::max(out[3], ys[k])};
  }
  if (!(out[0] <= out[2]))
    throw InputError("source mask " + quoted(path) +
                     ": no point of its extent can be transformed "
                     "from its CRS (" +
                     mask.crs_name + ") to the DEM's (" + dem.crs_name + ")" + fix);
  return out;
}

// Band 1 as inside flags: value > 0, not nodata (GDAL mask band), finite.
std::vector<std::uint8_t> read_flags(GDALDataset& ds, const fs::path& path) {
  std::vector<double> values;
  std::vector<std::uint8_t> inside;
  detail::read_values(ds, values, inside, path, kWhat);
  for (std::size_t k = 0; k < values.size(); ++k) inside[k] = inside[k] != 0 && values[k] > 0.0 ? 1 : 0;
  return inside;
}

}  // namespace

transport::MaskGrid read_source_mask(const fs::path& path, const GeoReference& dem) {
  DatasetPtr ds = detail::open_raster(path, kWhat,
                                      " (a relative mask path in a scene is relative to the scene file's folder)");
  // A mask may come in any CRS (it is reprojected), in feet as well as in metres.
  const GeoReference mask = detail::describe(*ds, path, kWhat, false);
  if (mask.crs_wkt.empty() && !dem.crs_wkt.empty())
    log::warning("source mask " + quoted(path) + " declares no CRS; taking the DEM's (" +
                 dem.crs_name + ")");
  if (!mask.crs_wkt.empty() && dem.crs_wkt.empty())
    log::warning("source mask " + quoted(path) + " has a CRS (" + mask.crs_name +
                 ") but the DEM declares none; its coordinates are taken as the DEM's");

  const auto d = dem.extent();
  const auto m = extent_in_dem_crs(mask, dem, path);
  if (!(m[0] < d[2] && d[0] < m[2] && m[1] < d[3] && d[1] < m[3]))
    throw InputError("source mask " + quoted(path) + " does not overlap the DEM: mask " +
                     extent_text(m) + ", DEM " + extent_text(d) +
                     (dem.crs_name.empty() ? "" : " (" + dem.crs_name + ")") +
                     "; check that the mask covers the DEM area and declares the right CRS");

  bool same_crs = mask.crs_wkt.empty() || dem.crs_wkt.empty();
  if (!same_crs) {
    OGRSpatialReference a, b;
    a.importFromWkt(mask.crs_wkt.c_str());
    b.importFromWkt(dem.crs_wkt.c_str());
    same_crs = a.IsSame(&b);
  }
  const bool same_grid = same_crs && mask.width == dem.width && mask.height == dem.height &&
                         mask.geotransform == dem.geotransform;
  if (!same_grid) {
    ds = detail::warp_to_memory(*ds, detail::onto_grid_args(mask, dem, "near"), path, kWhat,
                                "; reproject it to the DEM's CRS with gdalwarp first");
    log::info("source mask " + quoted(path) + " resampled by GDAL (nearest) onto the DEM grid");
  }
  const std::vector<std::uint8_t> flags = read_flags(*ds, path);

  // Place every cell by its centre in the DEM's local frame; this also turns GDAL's north-first
  // rows into the mask's south-first rows.
  transport::MaskGrid grid;
  grid.origin = dem.to_local(Vec2(d[0], d[1]));
  grid.dx = dem.pixel_width();
  grid.dy = dem.pixel_height();
  grid.nx = dem.width;
  grid.ny = dem.height;
  grid.inside.assign(static_cast<std::size_t>(grid.nx) * static_cast<std::size_t>(grid.ny), 0);
  GeoReference grid_geo = dem;
  double gt[6];
  ds->GetGeoTransform(gt);
  for (int k = 0; k < 6; ++k) grid_geo.geotransform[k] = gt[k];
  const int w = ds->GetRasterXSize();
  const int h = ds->GetRasterYSize();
  for (int row = 0; row < h; ++row)
    for (int col = 0; col < w; ++col) {
      if (!flags[static_cast<std::size_t>(row) * w + col]) continue;
      const Vec2 c = grid_geo.cell_centre_local(col, row) - grid.origin;
      const auto i = static_cast<long>(std::floor(c.x() / grid.dx));
      const auto j = static_cast<long>(std::floor(c.y() / grid.dy));
      if (i >= 0 && i < grid.nx && j >= 0 && j < grid.ny)
        grid.inside[static_cast<std::size_t>(j) * grid.nx + static_cast<std::size_t>(i)] = 1;
    }
  if (grid.inside_count() == 0)
    throw InputError("source mask " + quoted(path) +
                     " has no cell > 0 on the DEM grid (after nearest resampling onto the DEM's " +
                     text::format_number(grid.dx) +
                     " m cells); mark the source cells with "
                     "values > 0, and make features at least one DEM cell wide");
  return grid;
}

std::vector<transport::Source> resolve_sources(const std::vector<scene::SourceSpec>& specs,
                                               const GeoReference& dem) {
  return scene::resolve_sources(
      specs, dem, [&dem](const fs::path& file) { return read_source_mask(file, dem); });
}

}  // namespace sphflood::io
