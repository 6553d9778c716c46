// Reading back sphflood's own Float32 rasters by windows of rows (the ensemble reduction).
#include "sphflood/io/raster_reader.hpp"

#include <string>

#include "raster_input.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/io/raster_writer.hpp"

namespace sphflood::io {

terrain::GeoReference read_raster_grid(const std::filesystem::path& path) {
  detail::ensure_gdal_registered();
  auto ds = detail::open_raster(path, "member raster");
  return detail::describe(*ds, path, "member raster", false);
}

std::vector<float> read_raster_rows(const std::filesystem::path& path, const terrain::GeoReference& grid, int row0,
                                    int rows) {
  detail::ensure_gdal_registered();
  auto ds = detail::open_raster(path, "member raster");
  if (ds->GetRasterXSize() != grid.width || ds->GetRasterYSize() != grid.height)
    throw InputError("member raster " + path.string() + " is " + std::to_string(ds->GetRasterXSize()) + " x " +
                     std::to_string(ds->GetRasterYSize()) + " cells, the ensemble's grid " + std::to_string(grid.width) +
                     " x " + std::to_string(grid.height) + "; members must share the output grid (do not vary "
                     "output.resolution_m or the DEM)");
  std::vector<float> v(static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(rows));
  GDALRasterBand* band = ds->GetRasterBand(1);
  if (band->RasterIO(GF_Read, 0, row0, grid.width, rows, v.data(), grid.width, rows, GDT_Float32, 0, 0) != CE_None)
    throw InputError("cannot read rows " + std::to_string(row0) + "+" + std::to_string(rows) + " of " + path.string());
  int has_nodata = 0;
  const double nodata = band->GetNoDataValue(&has_nodata);
  if (has_nodata && static_cast<float>(nodata) != kNodata)
    for (float& x : v)
      if (x == static_cast<float>(nodata)) x = kNodata;
  return v;
}

}  // namespace sphflood::io
