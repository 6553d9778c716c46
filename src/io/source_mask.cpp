// Source masks with GDAL: open, CRS and overlap checks, nearest resampling onto the DEM grid.
#include "sphflood/io/source_mask.hpp"

#include <gdal_priv.h>
#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/io/gdal_session.hpp"

namespace sphflood::io {
namespace {

namespace fs = std::filesystem;
using terrain::GeoReference;

using detail::DatasetPtr;
using detail::extent_text;
using detail::quoted;

DatasetPtr open_mask(const fs::path& path) {
  detail::ensure_gdal_registered();
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError("source mask file " + quoted(path) +
                     " does not exist; check the path (a "
                     "relative mask path in a scene is relative to the scene file's folder)");
  if (fs::is_directory(path, ec))
    throw InputError("source mask " + quoted(path) + " is a directory, not a raster file");
  detail::GdalErrorCapture capture;
  DatasetPtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) {
    const std::string reason = capture.last_message();
    throw InputError("source mask file " + quoted(path) + " is not a raster GDAL can read" +
                     (reason.empty() ? "" : " (" + reason + ")") +
                     "; give a GeoTIFF or another single-band GDAL raster");
  }
  if (ds->GetRasterCount() != 1)
    throw InputError("source mask file " + quoted(path) + " has " +
                     std::to_string(ds->GetRasterCount()) +
                     " bands; a mask is a single-band raster (extract one with gdal_translate -b 1 "
                     "in.tif out.tif)");
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None)
    throw InputError("source mask file " + quoted(path) +
                     " has no geotransform (no georeferencing); assign one with gdal_translate "
                     "-a_ullr or gdal_edit.py");
  if (gt[2] != 0.0 || gt[4] != 0.0)
    throw InputError(
        "source mask file " + quoted(path) +
        " has a rotated geotransform; make it north-up first: gdalwarp in.tif out.tif");
  return ds;
}

GeoReference mask_geo(GDALDataset& ds) {
  GeoReference geo;
  geo.width = ds.GetRasterXSize();
  geo.height = ds.GetRasterYSize();
  double gt[6];
  ds.GetGeoTransform(gt);
  for (int k = 0; k < 6; ++k) geo.geotransform[k] = gt[k];
  if (const OGRSpatialReference* srs = ds.GetSpatialRef(); srs && !srs->IsEmpty()) {
    char* wkt = nullptr;
    const char* options[] = {"FORMAT=WKT2_2018", nullptr};
    srs->exportToWkt(&wkt, options);
    geo.crs_wkt = wkt ? wkt : "";
    CPLFree(wkt);
    geo.crs_name = srs->GetName() ? srs->GetName() : "";
  }
  return geo;
}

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

DatasetPtr warp_onto_dem(GDALDataset& src, const GeoReference& mask, const GeoReference& dem,
                         const fs::path& path) {
  const auto e = dem.extent();
  std::vector<std::string> args{"-of",
                                "MEM",
                                "-r",
                                "near",
                                "-te",
                                text::format_number(e[0], 17),
                                text::format_number(e[1], 17),
                                text::format_number(e[2], 17),
                                text::format_number(e[3], 17),
                                "-ts",
                                std::to_string(dem.width),
                                std::to_string(dem.height),
                                "-ot",
                                "Float64",
                                "-dstnodata",
                                "nan"};
  if (!dem.crs_wkt.empty()) {
    args.insert(args.end(), {"-t_srs", dem.crs_wkt});
    if (mask.crs_wkt.empty()) args.insert(args.end(), {"-s_srs", dem.crs_wkt});
  }
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  detail::GdalErrorCapture capture;
  GDALWarpAppOptions* options = GDALWarpAppOptionsNew(argv.data(), nullptr);
  if (!options) throw InputError("internal: invalid GDAL warp options for " + quoted(path));
  GDALDatasetH src_handle = GDALDataset::ToHandle(&src);
  int usage_error = 0;
  GDALDatasetH out = GDALWarp("", nullptr, 1, &src_handle, options, &usage_error);
  GDALWarpAppOptionsFree(options);
  if (!out)
    throw InputError("GDAL could not resample source mask " + quoted(path) +
                     " onto the DEM grid: " + capture.last_message() +
                     "; reproject it to the DEM's CRS with gdalwarp first");
  return DatasetPtr(GDALDataset::FromHandle(out));
}

// Band 1 as inside flags: value > 0, not nodata (GDAL mask band), finite.
std::vector<std::uint8_t> read_flags(GDALDataset& ds, const fs::path& path) {
  const int w = ds.GetRasterXSize();
  const int h = ds.GetRasterYSize();
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  std::vector<double> values(n);
  std::vector<std::uint8_t> valid(n, 1);
  GDALRasterBand* band = ds.GetRasterBand(1);
  detail::GdalErrorCapture capture;
  if (band->RasterIO(GF_Read, 0, 0, w, h, values.data(), w, h, GDT_Float64, 0, 0) != CE_None)
    throw InputError("cannot read the cells of source mask " + quoted(path) + ": " +
                     capture.last_message());
  if (!(band->GetMaskFlags() & GMF_ALL_VALID) &&
      band->GetMaskBand()->RasterIO(GF_Read, 0, 0, w, h, valid.data(), w, h, GDT_Byte, 0, 0) !=
          CE_None)
    throw InputError("cannot read the nodata mask of source mask " + quoted(path) + ": " +
                     capture.last_message());
  std::vector<std::uint8_t> inside(n);
  for (std::size_t k = 0; k < n; ++k)
    inside[k] = (valid[k] != 0 && std::isfinite(values[k]) && values[k] > 0.0) ? 1 : 0;
  return inside;
}

}  // namespace

transport::MaskGrid read_source_mask(const fs::path& path, const GeoReference& dem) {
  DatasetPtr ds = open_mask(path);
  const GeoReference mask = mask_geo(*ds);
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
    ds = warp_onto_dem(*ds, mask, dem, path);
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
