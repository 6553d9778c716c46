// Reading single-band rasters with GDAL (internal to the io module): every raster input goes
// through these, so that a bad file gets the same checks and the same kind of message whatever
// it is meant to be. `what` names the input in messages ("DEM", "initial depth", ...).
#pragma once

#include <gdal_priv.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sphflood/io/gdal_session.hpp"
#include "sphflood/terrain/geo_reference.hpp"

namespace sphflood::io::detail {

// Opens a raster read-only, refusing (InputError naming the file and the fix) a missing path
// (`missing_hint` is added to that message), a directory, an empty file, what GDAL cannot read,
// a zero size and more than one band.
DatasetPtr open_raster(const std::filesystem::path& path, const std::string& what,
                       const std::string& missing_hint = "");

// Size, geotransform, CRS (WKT, name, EPSG code where PROJ is confident), registration.
// Refuses rasters without georeferencing, rotated ones and zero pixel sizes; with
// `metres_only`, also a projected CRS in other units than metres.
terrain::GeoReference describe(GDALDataset& ds, const std::filesystem::path& path, const std::string& what,
                               bool metres_only = true);

// GDALWarp into an in-memory dataset with command-line style arguments; `fix` is added to the
// message when GDAL fails.
DatasetPtr warp_to_memory(GDALDataset& src, const std::vector<std::string>& args,
                          const std::filesystem::path& path, const std::string& what,
                          const std::string& fix = "");

// Band 1 as doubles and its validity (GDAL mask band; NaN and inf are invalid too).
void read_values(GDALDataset& ds, std::vector<double>& values, std::vector<std::uint8_t>& valid,
                 const std::filesystem::path& path, const std::string& what);

// warp_to_memory arguments that put a raster (georeferenced as `raster`) onto the DEM's grid,
// with GDAL's `resampling` ("average", "near", ...), Float64, NaN where it has no data.
std::vector<std::string> onto_grid_args(const terrain::GeoReference& raster, const terrain::GeoReference& dem,
                                        const std::string& resampling);

}  // namespace sphflood::io::detail
