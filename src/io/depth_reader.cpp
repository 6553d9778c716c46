// Initial-depth rasters with GDAL: checks, nodata as dry, average resampling onto the DEM grid.
#include "sphflood/io/depth_reader.hpp"

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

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

constexpr const char* kWhat = "initial depth";

// A nodata-free in-memory copy (nodata -> 0 m) with the source's georeferencing, so that
// GDAL's averaging counts dry holes as depth 0.
DatasetPtr dry_filled_copy(const GeoReference& geo, const std::vector<double>& depth,
                           const fs::path& path) {
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("MEM");
  detail::GdalErrorCapture capture;
  DatasetPtr mem(driver ? driver->Create("", geo.width, geo.height, 1, GDT_Float64, nullptr)
                        : nullptr);
  if (!mem)
    throw InputError("internal: no in-memory GDAL dataset for initial depth " + quoted(path) +
                     ": " + capture.last_message());
  double gt[6];
  for (int k = 0; k < 6; ++k) gt[k] = geo.geotransform[k];
  mem->SetGeoTransform(gt);
  if (!geo.crs_wkt.empty()) {
    OGRSpatialReference srs;
    srs.importFromWkt(geo.crs_wkt.c_str());
    mem->SetSpatialRef(&srs);
  }
  std::vector<double> copy = depth;
  if (mem->GetRasterBand(1)->RasterIO(GF_Write, 0, 0, geo.width, geo.height, copy.data(),
                                      geo.width, geo.height, GDT_Float64, 0, 0) != CE_None)
    throw InputError("internal: cannot stage initial depth " + quoted(path) + ": " +
                     capture.last_message());
  return mem;
}

}  // namespace

setup::WaterGrid read_initial_depth(const fs::path& path, const GeoReference& dem) {
  DatasetPtr ds = detail::open_raster(path, kWhat);
  const GeoReference geo = detail::describe(*ds, path, kWhat);

  // A depth field is not reprojected silently: depths belong to cells, and a CRS different from
  // the DEM's almost always means the raster was made for another terrain.
  if (!geo.crs_wkt.empty() && !dem.crs_wkt.empty()) {
    OGRSpatialReference a, b;
    a.importFromWkt(geo.crs_wkt.c_str());
    b.importFromWkt(dem.crs_wkt.c_str());
    if (!a.IsSame(&b))
      throw InputError(
          "initial depth " + quoted(path) + " is in " +
          (geo.crs_name.empty() ? std::string("another CRS") : geo.crs_name) +
          ", the DEM in " + (dem.crs_name.empty() ? std::string("another") : dem.crs_name) +
          "; reproject the depths onto the DEM first, e.g. gdalwarp -t_srs " +
          (dem.epsg ? "EPSG:" + std::to_string(*dem.epsg) : std::string("<DEM CRS>")) +
          " -r average depth.tif depth_dem.tif");
  } else if (geo.crs_wkt.empty() && !dem.crs_wkt.empty()) {
    log::warning("initial depth " + quoted(path) + " declares no CRS; taking the DEM's (" +
                 dem.crs_name + ")");
  } else if (!geo.crs_wkt.empty() && dem.crs_wkt.empty()) {
    log::warning("initial depth " + quoted(path) + " has a CRS (" + geo.crs_name +
                 ") but the DEM declares none; its coordinates are taken as the DEM's");
  }

  const auto d = dem.extent();
  const auto r = geo.extent();
  if (!(r[0] < d[2] && d[0] < r[2] && r[1] < d[3] && d[1] < r[3]))
    throw InputError("initial depth " + quoted(path) + " does not overlap the DEM: depth raster " +
                     extent_text(r) + ", DEM " + extent_text(d) +
                     (dem.crs_name.empty() ? "" : " (" + dem.crs_name + ")") +
                     "; check that it covers the reservoir and is in the DEM's CRS");

  // Check the source cells first, so that an error names a cell of the user's own raster.
  std::vector<double> values;
  std::vector<std::uint8_t> valid;
  detail::read_values(*ds, values, valid, path, kWhat);
  std::size_t source_nodata = 0;
  for (int row = 0; row < geo.height; ++row)
    for (int col = 0; col < geo.width; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * geo.width + col;
      // NaN and GDAL nodata are dry cells; an infinite depth is an error in the raster.
      if (!valid[k] && !std::isinf(values[k])) {
        values[k] = 0.0;
        ++source_nodata;
        continue;
      }
      if (!(values[k] >= 0.0) || std::isinf(values[k])) {
        const Vec2 c = geo.cell_centre_map(col, row);
        throw InputError("initial depth " + quoted(path) + ": depth " +
                         text::format_number(values[k]) + " m at cell (col " +
                         std::to_string(col) + ", row " + std::to_string(row) + ") at x = " +
                         text::format_number(c.x(), 12) + ", y = " +
                         text::format_number(c.y(), 12) +
                         " is not a depth >= 0; fix the raster, or mark dry cells 0 or nodata");
      }
    }

  std::fill(valid.begin(), valid.end(), std::uint8_t{1});  // nodata is depth 0 from here on

  const bool same_grid = geo.width == dem.width && geo.height == dem.height &&
                         geo.geotransform == dem.geotransform;
  GeoReference out_geo = geo;
  if (!same_grid) {
    DatasetPtr filled = dry_filled_copy(geo, values, path);
    ds = detail::warp_to_memory(*filled, detail::onto_grid_args(geo, dem, "average"), path, kWhat);
    detail::read_values(*ds, values, valid, path, kWhat);
    out_geo = detail::describe(*ds, path, kWhat);
    log::info("initial depth " + quoted(path) +
              " resampled by GDAL (area average) onto the DEM grid");
  }

  setup::WaterGrid water;
  water.width = dem.width;
  water.height = dem.height;
  water.cell_area = dem.pixel_width() * dem.pixel_height();
  water.depth.assign(static_cast<std::size_t>(dem.width) * static_cast<std::size_t>(dem.height),
                     0.0);
  water.source = "initial depth raster " + quoted(path);
  // Place each output cell by its centre on the DEM grid: GDAL's output is north-up, and the
  // DEM may store its rows the other way.
  std::size_t uncovered = 0;
  for (int row = 0; row < out_geo.height; ++row)
    for (int col = 0; col < out_geo.width; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * out_geo.width + col;
      const Vec2 c = out_geo.cell_centre_map(col, row);
      const auto& gt = dem.geotransform;
      const int dc = static_cast<int>(std::floor((c.x() - gt[0]) / gt[1]));
      const int dr = static_cast<int>(std::floor((c.y() - gt[3]) / gt[5]));
      if (dc < 0 || dr < 0 || dc >= dem.width || dr >= dem.height) continue;
      // Outside the raster's extent the warp leaves nodata: no water there.
      if (!valid[k]) {
        ++uncovered;
        continue;
      }
      water.depth[water.index(dc, dr)] = std::max(0.0, values[k]);
    }
  log::info("initial depth " + quoted(path) + ": " + std::to_string(water.wet_cells()) +
            " wet DEM cells, volume " + text::format_number(water.volume(), 6) +
            " m^3, max depth " + text::format_number(water.max_depth(), 6) + " m (" +
            std::to_string(source_nodata) + " nodata source cells as dry, " +
            std::to_string(uncovered) + " DEM cells outside the raster)");
  return water;
}

}  // namespace sphflood::io
