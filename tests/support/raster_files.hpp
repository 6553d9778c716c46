// Synthetic rasters written with GDAL: a GeoTIFF (or any driver) whose cell (col, row) holds a
// formula, with its size, geotransform, CRS, data type and nodata given by a RasterSpec; the
// default flat DEM read back as the run reads it.
#pragma once

#include <gdal_priv.h>
#include <ogr_spatialref.h>

#include <array>
#include <filesystem>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphflood/io/dem_reader.hpp"

namespace sphflood::testing {

struct RasterSpec {
  int width = 20, height = 10;
  std::array<double, 6> gt{500000.0, 10.0, 0.0, 4400000.0, 0.0, -10.0};
  int epsg = 32613;              // 0: no CRS
  GDALDataType type = GDT_Float32;
  std::string driver = "GTiff";
  bool has_nodata = false;
  double nodata = -9999.0;
  std::string area_or_point;     // "", "Area" or "Point"
};

// Writes a raster whose cell (col, row) holds value(col, row).
inline void write_raster(const std::filesystem::path& path, const RasterSpec& spec,
                         const std::function<double(int, int)>& value) {
  GDALAllRegister();
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(spec.driver.c_str());
  GDALDataset* ds = driver->Create(path.c_str(), spec.width, spec.height, 1, spec.type, nullptr);
  double gt[6];
  for (int k = 0; k < 6; ++k) gt[k] = spec.gt[k];
  if (!spec.area_or_point.empty()) ds->SetMetadataItem("AREA_OR_POINT", spec.area_or_point.c_str());
  ds->SetGeoTransform(gt);
  if (spec.epsg) {
    OGRSpatialReference srs;
    srs.importFromEPSG(spec.epsg);
    ds->SetSpatialRef(&srs);
  }
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (spec.has_nodata) band->SetNoDataValue(spec.nodata);
  std::vector<double> data(static_cast<std::size_t>(spec.width) * spec.height);
  for (int row = 0; row < spec.height; ++row)
    for (int col = 0; col < spec.width; ++col) data[row * spec.width + col] = value(col, row);
  const CPLErr written = band->RasterIO(GF_Write, 0, 0, spec.width, spec.height, data.data(), spec.width,
                       spec.height, GDT_Float64, 0, 0);
  GDALClose(ds);
  if (written != CE_None) throw std::runtime_error("test raster not written: " + path.string());
}

// The default test DEM: 20 x 10 cells of 10 m, upper-left (500000, 4400000), UTM 13N, flat at
// 100 m, written to <dir>/dem.tif and read by io::read_dem.
inline terrain::Dem flat_test_dem(const std::filesystem::path& dir) {
  write_raster(dir / "dem.tif", RasterSpec{}, [](int, int) { return 100.0; });
  return io::read_dem(dir / "dem.tif");
}

}  // namespace sphflood::testing
