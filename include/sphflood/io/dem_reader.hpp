// Reads DEM and Manning-roughness rasters with GDAL into the terrain module's grids.
#pragma once

#include <filesystem>
#include <string>

#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"

namespace sphflood::io {

// What to do with a DEM whose CRS is geographic (degrees).
enum class GeographicPolicy {
  kReproject,  // warp to the WGS 84 / UTM zone of the DEM's centre (bilinear), and say so
  kRefuse,     // stop with an error that names the gdalwarp command to run
};

GeographicPolicy geographic_policy_from_name(const std::string& name);  // "reproject" | "refuse"

struct DemReadOptions {
  GeographicPolicy geographic = GeographicPolicy::kReproject;
  // Coarser bed spacing (m) obtained by GDAL averaging; 0 keeps the DEM's own resolution.
  double bed_spacing_m = 0.0;
};

// Reads a single-band raster of any numeric type as elevations. Nodata, NaN and +-inf cells
// become invalid (the mask), never elevations. Throws InputError naming the file and the fix.
terrain::Dem read_dem(const std::filesystem::path& path, const DemReadOptions& options = {});

// Manning n from a raster, resampled onto the DEM grid with GDAL when the grids differ.
// Values <= 0 or > 1 are errors naming the file and the cell.
terrain::Roughness read_roughness(const std::filesystem::path& path, const terrain::Dem& dem);

// Manning n from a text that is either a number or a raster path.
terrain::Roughness roughness_from_spec(const std::string& spec, const terrain::Dem& dem);

// Validates a constant Manning n.
terrain::Roughness constant_roughness(double n);

}  // namespace sphflood::io
