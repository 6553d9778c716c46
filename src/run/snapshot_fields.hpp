// The fields written at every output time, one row each: a GeoTIFF (and its quick look for a
// concentration) per output time and a variable of forecast.nc. A new snapshot field is one row.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sphflood/io/field_sampler.hpp"
#include "sphflood/io/netcdf_stack.hpp"
#include "sphflood/io/raster_writer.hpp"
#include "sphflood/transport/decay.hpp"

namespace sphflood::run::detail {

struct SnapshotField {
  std::string name;       // file stem and forecast.nc variable: depth -> depth_t000400.tif
  io::RasterMeta band;    // GeoTIFF band description and unit
  std::string long_name;  // forecast.nc long_name
  std::string legend;     // quick-look legend (concentrations only)
  io::ColourRamp ramp = io::ColourRamp::kDepth;
  bool raster = true;  // a GeoTIFF per output time (false: forecast.nc only)
  int species = -1;    // the concentration of species `species` (0: the first); -1: a flow field
  double (*flow)(const io::GridSampler&, std::size_t) = nullptr;  // a flow field's value in a wet cell
};

// depth, speed, u, v (forecast.nc only), the first species as `concentration`, and each further
// species as `concentration_<name>`; `first_label` names the first species in its band.
std::vector<SnapshotField> snapshot_fields(const std::vector<transport::Species>& species,
                                           const std::string& first_label);

// The field's value in wet cell k of the last sample.
double snapshot_value(const SnapshotField& f, const io::GridSampler& g, std::size_t k);

// forecast.nc's variables, in the table's order.
std::vector<io::StackVariable> netcdf_variables(const std::vector<SnapshotField>& fields);

}  // namespace sphflood::run::detail
