// Initial-depth rasters with GDAL: checks, nodata as dry, average resampling onto the DEM grid.
#include "sphflood/io/depth_reader.hpp"

#include <gdal_priv.h>
#include <gdal_utils.h>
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

namespace sphflood::io {
namespace {

namespace fs = std::filesystem;
using terrain::GeoReference;

using detail::DatasetPtr;
using detail::extent_text;
using detail::quoted;

DatasetPtr open_depth(const fs::path& path) {
  detail::ensure_gdal_registered();
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError("initial depth file " + quoted(path) + " does not exist; check the path");
  if (fs::is_directory(path, ec))
    throw InputError("initial depth " + quoted(path) + " is a directory, not a raster file");
  if (fs::file_size(path, ec) == 0)
    throw InputError("initial depth file " + quoted(path) +
                     " is empty (0 bytes); it is not a raster — re-export it");
  detail::GdalErrorCapture capture;
  DatasetPtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) {
    const std::string reason = capture.last_message();
    throw InputError("initial depth file " + quoted(path) + " is not a raster GDAL can read" +
                     (reason.empty() ? "" : " (" + reason + ")") +
                     "; give a GeoTIFF or another single-band GDAL raster of depths in metres");
  }
  if (ds->GetRasterCount() != 1)
    throw InputError("initial depth file " + quoted(path) + " has " +
                     std::to_string(ds->GetRasterCount()) +
                     " bands; a depth raster is single-band (extract one with gdal_translate -b 1 "
                     "in.tif out.tif)");
  double gt[6];
  if (ds->GetGeoTransform(gt) != CE_None)
    throw InputError("initial depth file " + quoted(path) +
                     " has no geotransform (no georeferencing); assign one with gdal_translate "
                     "-a_ullr or gdal_edit.py");
  if (gt[2] != 0.0 || gt[4] != 0.0)
    throw InputError("initial depth file " + quoted(path) +
                     " has a rotated geotransform; make it north-up first: "
                     "gdalwarp in.tif out.tif");
  if (gt[1] == 0.0 || gt[5] == 0.0)
    throw InputError("initial depth file " + quoted(path) +
                     " has a zero pixel size in its geotransform");
  return ds;
}

GeoReference raster_geo(GDALDataset& ds) {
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

// Band 1 as doubles; `valid` from the GDAL mask band and NaN (the usual float nodata).
void read_band(GDALDataset& ds, std::vector<double>& values, std::vector<std::uint8_t>& valid,
               const fs::path& path) {
  const int w = ds.GetRasterXSize();
  const int h = ds.GetRasterYSize();
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  values.resize(n);
  valid.assign(n, 1);
  GDALRasterBand* band = ds.GetRasterBand(1);
  detail::GdalErrorCapture capture;
  if (band->RasterIO(GF_Read, 0, 0, w, h, values.data(), w, h, GDT_Float64, 0, 0) != CE_None)
    throw InputError("cannot read the cells of initial depth " + quoted(path) + ": " +
                     capture.last_message());
  if (!(band->GetMaskFlags() & GMF_ALL_VALID) &&
      band->GetMaskBand()->RasterIO(GF_Read, 0, 0, w, h, valid.data(), w, h, GDT_Byte, 0, 0) !=
          CE_None)
    throw InputError("cannot read the nodata mask of initial depth " + quoted(path) + ": " +
                     capture.last_message());
  for (std::size_t k = 0; k < n; ++k)
    if (std::isnan(values[k])) valid[k] = 0;
}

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

DatasetPtr warp_onto_dem(GDALDataset& src, const GeoReference& raster, const GeoReference& dem,
                         const fs::path& path) {
  const auto e = dem.extent();
  std::vector<std::string> args{"-of", "MEM", "-r", "average",
                                "-te", text::format_number(e[0], 17),
                                text::format_number(e[1], 17), text::format_number(e[2], 17),
                                text::format_number(e[3], 17), "-ts",
                                std::to_string(dem.width), std::to_string(dem.height),
                                "-ot", "Float64", "-dstnodata", "nan"};
  if (!dem.crs_wkt.empty()) {
    args.insert(args.end(), {"-t_srs", dem.crs_wkt});
    if (raster.crs_wkt.empty()) args.insert(args.end(), {"-s_srs", dem.crs_wkt});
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
    throw InputError("GDAL could not resample initial depth " + quoted(path) +
                     " onto the DEM grid: " + capture.last_message());
  return DatasetPtr(GDALDataset::FromHandle(out));
}

}  // namespace

setup::WaterGrid read_initial_depth(const fs::path& path, const GeoReference& dem) {
  DatasetPtr ds = open_depth(path);
  const GeoReference geo = raster_geo(*ds);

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
  read_band(*ds, values, valid, path);
  std::size_t source_nodata = 0;
  for (int row = 0; row < geo.height; ++row)
    for (int col = 0; col < geo.width; ++col) {
      const std::size_t k = static_cast<std::size_t>(row) * geo.width + col;
      if (!valid[k]) {
        values[k] = 0.0;
        ++source_nodata;
        continue;
      }
      if (!std::isfinite(values[k]) || values[k] < 0.0) {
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
    ds = warp_onto_dem(*filled, geo, dem, path);
    read_band(*ds, values, valid, path);
    double gt[6];
    ds->GetGeoTransform(gt);
    for (int k = 0; k < 6; ++k) out_geo.geotransform[k] = gt[k];
    out_geo.width = ds->GetRasterXSize();
    out_geo.height = ds->GetRasterYSize();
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
