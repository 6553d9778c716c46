// Rasters read back with GDAL as a run wrote them: size, geotransform, EPSG code, nodata and
// band 1's values, and those values as doubles with nodata read as 0.
#pragma once

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace sphflood::testing {

// A single-band raster as written: size, geotransform, EPSG code, nodata and values (empty when
// the file cannot be read).
struct RasterData {
  int width = 0, height = 0;
  std::array<double, 6> gt{};
  std::string epsg;
  double nodata = 0.0;
  std::vector<float> values;
};

inline RasterData read_raster(const std::filesystem::path& path) {
  GDALAllRegister();
  RasterData r;
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly));
  if (!ds) return r;
  r.width = ds->GetRasterXSize();
  r.height = ds->GetRasterYSize();
  ds->GetGeoTransform(r.gt.data());
  if (const OGRSpatialReference* srs = ds->GetSpatialRef())
    if (const char* code = srs->GetAuthorityCode(nullptr)) r.epsg = code;
  GDALRasterBand* band = ds->GetRasterBand(1);
  r.nodata = band->GetNoDataValue();
  r.values.resize(static_cast<std::size_t>(r.width) * r.height);
  if (band->RasterIO(GF_Read, 0, 0, r.width, r.height, r.values.data(), r.width, r.height, GDT_Float32, 0, 0) !=
      CE_None)
    r.values.clear();
  GDALClose(ds);
  return r;
}

// A raster's values as doubles with nodata read as 0 (a dry cell: probability and C zero).
inline std::vector<double> values_or_zero(const std::filesystem::path& path) {
  const RasterData r = read_raster(path);
  std::vector<double> v(r.values.begin(), r.values.end());
  for (double& x : v)
    if (x == r.nodata) x = 0.0;
  return v;
}

}  // namespace sphflood::testing
