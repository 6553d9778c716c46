// Pollutant-source masks from rasters (GDAL), resampled onto the DEM grid in its local frame.
#pragma once

#include <filesystem>
#include <vector>

#include "sphflood/scene/sources.hpp"
#include "sphflood/terrain/geo_reference.hpp"
#include "sphflood/transport/sources.hpp"

namespace sphflood::io {

// Reads any single-band GDAL raster as a source region: a cell is inside when its value is > 0
// and it is not nodata (nor NaN). The raster is resampled by GDAL (nearest neighbour, so a
// feature thinner than a DEM cell can vanish) onto the DEM grid, reprojected from its own CRS
// when it differs, so the result has the DEM's cells in the DEM's local frame: origin = local
// lower-left corner, dx, dy = the DEM's pixel sizes, j = 0 the southern row. A raster without a
// CRS is taken to be in the DEM's. InputError naming the file and the fix when it is missing or
// unreadable, has several bands, a rotated or missing geotransform, a CRS that cannot be
// transformed to the DEM's, no overlap with the DEM, or no inside cell on the DEM grid.
transport::MaskGrid read_source_mask(const std::filesystem::path& path,
                                     const terrain::GeoReference& dem);

// scene::resolve_sources with read_source_mask bound to the DEM.
std::vector<transport::Source> resolve_sources(const std::vector<scene::SourceSpec>& specs,
                                               const terrain::GeoReference& dem);

}  // namespace sphflood::io
