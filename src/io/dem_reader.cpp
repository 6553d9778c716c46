// DEM and roughness ingestion with GDAL: masks, CRS checks, reprojection, resampling.
#include "sphflood/io/dem_reader.hpp"

#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdlib>
#include <memory>
#include <sstream>
#include <vector>

#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/io/gdal_session.hpp"
#include "raster_input.hpp"

namespace sphflood::io {
namespace {

namespace fs = std::filesystem;
using terrain::Dem;
using terrain::GeoReference;

using detail::DatasetPtr;
using detail::describe;
using detail::open_raster;
using detail::read_values;
using detail::warp_to_memory;
using detail::extent_text;
using detail::quoted;

// WGS 84 / UTM zone EPSG code for the centre of a geographic raster (lon = x, lat = y).
int utm_epsg_for(const GeoReference& geo) {
  const auto e = geo.extent();
  const double lon = 0.5 * (e[0] + e[2]);
  const double lat = 0.5 * (e[1] + e[3]);
  int zone = static_cast<int>(std::floor((lon + 180.0) / 6.0)) + 1;
  zone = std::clamp(zone, 1, 60);
  return (lat >= 0.0 ? 32600 : 32700) + zone;
}

}  // namespace

GeographicPolicy geographic_policy_from_name(const std::string& name) {
  if (name == "reproject") return GeographicPolicy::kReproject;
  if (name == "refuse") return GeographicPolicy::kRefuse;
  throw InputError("dem.geographic must be \"reproject\" or \"refuse\" (got \"" + name + "\")");
}

Dem read_dem(const fs::path& path, const DemReadOptions& options) {
  DatasetPtr ds = open_raster(path, "DEM");
  Dem dem;
  dem.source = path.string();
  dem.geo = describe(*ds, path, "DEM");

  if (dem.geo.geographic) {
    const int epsg = utm_epsg_for(dem.geo);
    if (options.geographic == GeographicPolicy::kRefuse)
      throw InputError("DEM " + quoted(path) + " is in a geographic CRS (" + dem.geo.crs_name +
                       ", degrees) and dem.geographic = \"refuse\"; reproject it to metres, e.g. "
                       "gdalwarp -t_srs EPSG:" + std::to_string(epsg) +
                       " -r bilinear in.tif out.tif, or set dem.geographic = \"reproject\"");
    // Square target pixels with the source's ground resolution (geometric mean of the two
    // directions at the centre latitude), rounded to 0.1 m.
    const auto e = dem.geo.extent();
    const double lat = 0.5 * (e[1] + e[3]) * kPi / 180.0;
    const double dx_m = dem.geo.pixel_width() * 111320.0 * std::cos(lat);
    const double dy_m = dem.geo.pixel_height() * 110574.0;
    const double res = std::max(0.1, std::round(std::sqrt(dx_m * dy_m) * 10.0) / 10.0);
    const std::string res_text = text::format_number(res);
    ds = warp_to_memory(*ds, {"-t_srs", "EPSG:" + std::to_string(epsg), "-r", "bilinear", "-tr",
                              res_text, res_text, "-tap", "-ot", "Float64", "-dstnodata", "nan"},
                        path, "DEM");
    const std::string from = dem.geo.crs_name;
    dem.geo = describe(*ds, path, "DEM");
    dem.reprojection_note = "reprojected from " + from + " (degrees) to EPSG:" +
                            std::to_string(epsg) + " (" + dem.geo.crs_name +
                            ") with GDAL bilinear warping at " + res_text + " m";
    log::info("DEM " + quoted(path) + ": " + dem.reprojection_note);
  }

  if (options.bed_spacing_m > 0.0) {
    const double native = 0.5 * (dem.geo.pixel_width() + dem.geo.pixel_height());
    if (options.bed_spacing_m < native * (1.0 - 1e-9))
      throw InputError("bed.spacing_m = " + text::format_number(options.bed_spacing_m) +
                       " m is finer than the DEM's " + text::format_number(native) +
                       " m cells; it may only coarsen the bed (or be 0 for the DEM resolution)");
    if (options.bed_spacing_m > native * (1.0 + 1e-9)) {
      // Keep the upper-left corner so that the coarse grid stays aligned with the DEM.
      const auto& gt = dem.geo.geotransform;
      const double s = options.bed_spacing_m;
      const int w = std::max(1, static_cast<int>(std::ceil(dem.geo.width * std::abs(gt[1]) / s)));
      const int h = std::max(1, static_cast<int>(std::ceil(dem.geo.height * std::abs(gt[5]) / s)));
      const double x0 = gt[0], y0 = gt[3];
      const double x1 = x0 + w * s * (gt[1] > 0 ? 1 : -1);
      const double y1 = y0 + h * s * (gt[5] > 0 ? 1 : -1);
      ds = warp_to_memory(*ds, {"-r", "average", "-te", text::format_number(std::min(x0, x1), 17),
                                text::format_number(std::min(y0, y1), 17),
                                text::format_number(std::max(x0, x1), 17),
                                text::format_number(std::max(y0, y1), 17), "-ts",
                                std::to_string(w), std::to_string(h), "-ot", "Float64",
                                "-dstnodata", "nan"},
                          path, "DEM");
      const std::string crs_name = dem.geo.crs_name;
      const auto epsg = dem.geo.epsg;
      dem.geo = describe(*ds, path, "DEM");
      if (dem.geo.crs_name.empty()) dem.geo.crs_name = crs_name;
      if (!dem.geo.epsg) dem.geo.epsg = epsg;
      log::info("DEM " + quoted(path) + ": bed averaged by GDAL to " + text::format_number(s) +
                " m cells (" + std::to_string(w) + " x " + std::to_string(h) + ")");
    }
  }

  read_values(*ds, dem.elevation, dem.valid, path, "DEM");
  dem.geo.set_origin_lower_left();
  if (dem.valid_count() == 0)
    throw InputError("DEM " + quoted(path) +
                     " has no valid cells (every cell is nodata, NaN or inf); check its nodata "
                     "value with gdalinfo");
  if (dem.geo.crs_wkt.empty())
    log::warning("DEM " + quoted(path) +
                 " declares no CRS; its coordinates are taken as metres in a local frame");
  return dem;
}

terrain::Roughness constant_roughness(double n) {
  if (!(n > 0.0) || n > 1.0)
    throw InputError("roughness (Manning n) must be in (0, 1] s/m^(1/3); got " +
                     text::format_number(n) + " (typical: 0.012 concrete ... 0.1 dense brush)");
  terrain::Roughness r;
  r.constant = n;
  r.source = "constant " + text::format_number(n);
  return r;
}

terrain::Roughness read_roughness(const fs::path& path, const Dem& dem) {
  DatasetPtr ds = open_raster(path, "roughness");
  GeoReference geo = describe(*ds, path, "roughness");

  // Check the source cells first, so that the error names a cell of the user's own raster.
  {
    std::vector<double> values;
    std::vector<std::uint8_t> valid;
    read_values(*ds, values, valid, path, "roughness");
    for (int row = 0; row < geo.height; ++row)
      for (int col = 0; col < geo.width; ++col) {
        const std::size_t k = static_cast<std::size_t>(row) * geo.width + col;
        if (!valid[k]) continue;
        if (!(values[k] > 0.0) || values[k] > 1.0) {
          const Vec2 c = geo.cell_centre_map(col, row);
          throw InputError("roughness " + quoted(path) + ": Manning n = " +
                           text::format_number(values[k]) + " at cell (col " +
                           std::to_string(col) + ", row " + std::to_string(row) + ") at x = " +
                           text::format_number(c.x(), 12) + ", y = " +
                           text::format_number(c.y(), 12) +
                           " is outside (0, 1] s/m^(1/3); fix the raster or mark the cell nodata");
        }
      }
  }

  const bool same_grid = geo.width == dem.geo.width && geo.height == dem.geo.height &&
                         geo.geotransform == dem.geo.geotransform;
  if (!same_grid) {
    const auto e = dem.geo.extent();
    std::vector<std::string> args{"-r", "average",
                                  "-te", text::format_number(e[0], 17),
                                  text::format_number(e[1], 17), text::format_number(e[2], 17),
                                  text::format_number(e[3], 17), "-ts",
                                  std::to_string(dem.geo.width), std::to_string(dem.geo.height),
                                  "-ot", "Float64", "-dstnodata", "nan"};
    if (!dem.geo.crs_wkt.empty()) {
      args.insert(args.end(), {"-t_srs", dem.geo.crs_wkt});
      if (geo.crs_wkt.empty()) {
        log::warning("roughness " + quoted(path) + " declares no CRS; taking the DEM's");
        args.insert(args.end(), {"-s_srs", dem.geo.crs_wkt});
      }
    }
    ds = warp_to_memory(*ds, args, path, "roughness");
    log::info("roughness " + quoted(path) + " resampled by GDAL onto the DEM grid");
  }

  terrain::Roughness r;
  r.source = path.string();
  std::vector<std::uint8_t> valid;
  read_values(*ds, r.per_cell, valid, path, "roughness");
  std::size_t uncovered = 0;
  int first_col = -1, first_row = -1;
  for (int row = 0; row < dem.geo.height; ++row)
    for (int col = 0; col < dem.geo.width; ++col) {
      const std::size_t k = dem.index(col, row);
      if (dem.valid[k] && !valid[k]) {
        if (uncovered++ == 0) first_col = col, first_row = row;
      }
    }
  if (uncovered > 0) {
    const Vec2 c = dem.geo.cell_centre_map(first_col, first_row);
    throw InputError("roughness " + quoted(path) + " does not cover " + std::to_string(uncovered) +
                     " valid DEM cells (first: DEM col " + std::to_string(first_col) + ", row " +
                     std::to_string(first_row) + " at x = " + text::format_number(c.x(), 12) +
                     ", y = " + text::format_number(c.y(), 12) +
                     "); extend the roughness raster over the whole DEM");
  }
  return r;
}

terrain::Roughness roughness_from_spec(const std::string& spec, const Dem& dem) {
  char* end = nullptr;
  const double n = std::strtod(spec.c_str(), &end);
  if (!spec.empty() && end && *end == '\0') return constant_roughness(n);
  return read_roughness(spec, dem);
}

}  // namespace sphflood::io
