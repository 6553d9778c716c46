// Reads an initial water-depth raster with GDAL onto the DEM grid as a setup::WaterGrid.
#pragma once

#include <filesystem>

#include "sphflood/setup/initial_water.hpp"
#include "sphflood/terrain/geo_reference.hpp"

namespace sphflood::io {

// Depth (m) per DEM cell from any single-band GDAL raster. Every valid source cell must hold a
// finite depth >= 0 (InputError naming the source cell, by col/row and map coordinates,
// otherwise); nodata cells mean depth 0. When the grid differs from the DEM's, GDAL resamples
// it onto the DEM grid by area-weighted averaging (-r average, as the roughness), with nodata
// already replaced by 0 so that a dry hole pulls the average down instead of being skipped:
// the volume sum d A is kept to the resampling of the cell edges. DEM cells outside the
// raster get depth 0 (the raster may cover only the reservoir). A raster without a CRS is taken
// to be in the DEM's (warning).
//
// InputError naming the file and the fix when it is missing, a directory, empty or unreadable,
// has several bands, a rotated or missing geotransform, a CRS different from the DEM's (no
// silent reprojection of a depth field: the message gives the gdalwarp command), or no overlap
// with the DEM extent. The result has no level (seeding then uses each cell's depth); run
// setup::clear_nodata_cells with the DEM afterwards.
setup::WaterGrid read_initial_depth(const std::filesystem::path& path,
                                    const terrain::GeoReference& dem);

}  // namespace sphflood::io
