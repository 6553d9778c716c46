// Reading single-band rasters with GDAL for every input (DEM, roughness, initial depth,
// source and refinement masks): the same checks and messages, one implementation.
#include "raster_input.hpp"

#include <gdal_utils.h>
#include <ogr_spatialref.h>

#include <cmath>
#include <cstdlib>

#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"

namespace sphflood::io::detail {

namespace fs = std::filesystem;
using terrain::GeoReference;

DatasetPtr open_raster(const fs::path& path, const std::string& what, const std::string& missing_hint) {
  detail::ensure_gdal_registered();
  std::error_code ec;
  if (!fs::exists(path, ec))
    throw InputError(what + " file " + quoted(path) + " does not exist; check the path" + missing_hint);
  if (fs::is_directory(path, ec))
    throw InputError(what + " " + quoted(path) + " is a directory, not a raster file");
  if (fs::file_size(path, ec) == 0)
    throw InputError(what + " file " + quoted(path) +
                     " is empty (0 bytes); it is not a raster — re-export or re-download it");
  detail::GdalErrorCapture capture;
  DatasetPtr ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  if (!ds) {
    std::string reason = capture.last_message();
    throw InputError(what + " file " + quoted(path) +
                     " is not a raster GDAL can read" + (reason.empty() ? "" : " (" + reason + ")") +
                     "; give a GeoTIFF or another single-band GDAL raster");
  }
  if (ds->GetRasterXSize() <= 0 || ds->GetRasterYSize() <= 0)
    throw InputError(what + " file " + quoted(path) + " has zero size (" +
                     std::to_string(ds->GetRasterXSize()) + " x " +
                     std::to_string(ds->GetRasterYSize()) + " cells)");
  if (ds->GetRasterCount() != 1)
    throw InputError(what + " file " + quoted(path) + " has " +
                     std::to_string(ds->GetRasterCount()) +
                     " bands; sphflood needs a single-band raster (extract one with "
                     "gdal_translate -b 1 in.tif out.tif)");
  return ds;
}

GeoReference describe(GDALDataset& ds, const fs::path& path, const std::string& what, bool metres_only) {
  GeoReference geo;
  geo.width = ds.GetRasterXSize();
  geo.height = ds.GetRasterYSize();
  double gt[6];
  if (ds.GetGeoTransform(gt) != CE_None)
    throw InputError(what + " file " + quoted(path) +
                     " has no geotransform (no georeferencing); assign one with "
                     "gdal_translate -a_ullr or gdal_edit.py");
  for (int k = 0; k < 6; ++k) geo.geotransform[k] = gt[k];
  if (geo.rotated())
    throw InputError(what + " file " + quoted(path) +
                     " has a rotated geotransform (terms " + text::format_number(gt[2]) + ", " +
                     text::format_number(gt[4]) +
                     "); make it north-up first: gdalwarp in.tif north_up.tif");
  if (gt[1] == 0.0 || gt[5] == 0.0)
    throw InputError(what + " file " + quoted(path) + " has a zero pixel size in its geotransform");
  if (std::abs(std::abs(gt[1]) - std::abs(gt[5])) > 1e-6 * std::abs(gt[1]))
    log::info(what + " " + quoted(path) + ": non-square pixels (" + text::format_number(gt[1]) +
              " x " + text::format_number(std::abs(gt[5])) + ")");
  const char* aop = ds.GetMetadataItem(GDALMD_AREA_OR_POINT);
  geo.point_registered = aop && std::string(aop) == GDALMD_AOP_POINT;

  if (const OGRSpatialReference* srs = ds.GetSpatialRef(); srs && !srs->IsEmpty()) {
    char* wkt = nullptr;
    const char* options[] = {"FORMAT=WKT2_2018", nullptr};
    srs->exportToWkt(&wkt, options);
    geo.crs_wkt = wkt ? wkt : "";
    CPLFree(wkt);
    geo.crs_name = srs->GetName() ? srs->GetName() : "";
    geo.geographic = srs->IsGeographic();
    const char* code = srs->GetAuthorityCode(nullptr);
    const char* authority = srs->GetAuthorityName(nullptr);
    if (code && authority && std::string(authority) == "EPSG") geo.epsg = std::atoi(code);
    if (!geo.epsg) {
      // BOUNDCRS and ESRI-style definitions often carry no code; ask PROJ for a confident match.
      int count = 0;
      int* confidence = nullptr;
      OGRSpatialReferenceH* matches = srs->FindMatches(nullptr, &count, &confidence);
      for (int k = 0; k < count; ++k) {
        const auto* match = OGRSpatialReference::FromHandle(matches[k]);
        const char* mcode = match->GetAuthorityCode(nullptr);
        const char* mauth = match->GetAuthorityName(nullptr);
        if (confidence[k] >= 70 && mcode && mauth && std::string(mauth) == "EPSG") {
          geo.epsg = std::atoi(mcode);
          break;
        }
      }
      OSRFreeSRSArray(matches);
      CPLFree(confidence);
    }
    if (metres_only && srs->IsProjected()) {
      const double to_metre = srs->GetLinearUnits(nullptr);
      if (std::abs(to_metre - 1.0) > 1e-9)
        throw InputError(what + " file " + quoted(path) + " uses a projected CRS in units of " +
                         text::format_number(to_metre) +
                         " m; sphflood works in metres: reproject it, e.g. gdalwarp -t_srs "
                         "EPSG:<metric UTM code> in.tif out.tif");
    }
  } else {
    geo.crs_name = "";
  }
  return geo;
}

DatasetPtr warp_to_memory(GDALDataset& src, const std::vector<std::string>& args, const fs::path& path,
                          const std::string& what, const std::string& fix) {
  std::vector<char*> argv;
  std::vector<std::string> storage = args;
  storage.insert(storage.begin(), {"-of", "MEM"});
  for (auto& a : storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  detail::GdalErrorCapture capture;
  GDALWarpAppOptions* options = GDALWarpAppOptionsNew(argv.data(), nullptr);
  if (!options) throw InputError("internal: invalid GDAL warp options for " + quoted(path));
  GDALDatasetH src_handle = GDALDataset::ToHandle(&src);
  int usage_error = 0;
  GDALDatasetH out = GDALWarp("", nullptr, 1, &src_handle, options, &usage_error);
  GDALWarpAppOptionsFree(options);
  if (!out)
    throw InputError("GDAL could not resample " + what + " " + quoted(path) + ": " +
                     capture.last_message() + fix);
  return DatasetPtr(GDALDataset::FromHandle(out));
}

void read_values(GDALDataset& ds, std::vector<double>& values, std::vector<std::uint8_t>& valid,
                 const fs::path& path, const std::string& what) {
  const int w = ds.GetRasterXSize();
  const int h = ds.GetRasterYSize();
  const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h);
  values.resize(n);
  valid.resize(n);
  GDALRasterBand* band = ds.GetRasterBand(1);
  detail::GdalErrorCapture capture;
  if (band->RasterIO(GF_Read, 0, 0, w, h, values.data(), w, h, GDT_Float64, 0, 0) != CE_None)
    throw InputError("cannot read the cells of " + what + " " + quoted(path) + ": " +
                     capture.last_message());
  GDALRasterBand* mask = band->GetMaskBand();
  if (band->GetMaskFlags() & GMF_ALL_VALID) {
    std::fill(valid.begin(), valid.end(), std::uint8_t{1});
  } else if (mask->RasterIO(GF_Read, 0, 0, w, h, valid.data(), w, h, GDT_Byte, 0, 0) != CE_None) {
    throw InputError("cannot read the nodata mask of " + what + " " + quoted(path) + ": " +
                     capture.last_message());
  }
  for (std::size_t k = 0; k < n; ++k) valid[k] = (valid[k] != 0 && std::isfinite(values[k])) ? 1 : 0;
}

std::vector<std::string> onto_grid_args(const GeoReference& raster, const GeoReference& dem,
                                        const std::string& resampling) {
  const auto e = dem.extent();
  std::vector<std::string> args{"-r", resampling,
                                "-te", text::format_number(e[0], 17), text::format_number(e[1], 17),
                                text::format_number(e[2], 17), text::format_number(e[3], 17),
                                "-ts", std::to_string(dem.width), std::to_string(dem.height),
                                "-ot", "Float64", "-dstnodata", "nan"};
  if (!dem.crs_wkt.empty()) {
    args.insert(args.end(), {"-t_srs", dem.crs_wkt});
    if (raster.crs_wkt.empty()) args.insert(args.end(), {"-s_srs", dem.crs_wkt});
  }
  return args;
}

}  // namespace sphflood::io::detail
