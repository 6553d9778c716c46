// Reading back the Float32 rasters sphflood wrote (ensemble reduction): the grid, and a window
// of rows, so that a reduction over many members holds a few rows of each at a time.
#pragma once

#include <filesystem>
#include <vector>

#include "sphflood/terrain/geo_reference.hpp"

namespace sphflood::io {

// The grid (size, geotransform, CRS) of a single-band raster. InputError naming the file when
// it cannot be read.
terrain::GeoReference read_raster_grid(const std::filesystem::path& path);

// Rows [row0, row0 + rows) of band 1 as floats, row-major; the file's nodata value becomes
// kNodata. InputError naming the file when it cannot be read or its size differs from `grid`.
std::vector<float> read_raster_rows(const std::filesystem::path& path, const terrain::GeoReference& grid, int row0,
                                    int rows);

}  // namespace sphflood::io
