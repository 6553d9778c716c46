// What the GeoPackage writers share: field lists, NULL for missing values, and the whole-file
// write under a temporary name.
#pragma once

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <filesystem>
#include <functional>
#include <string>

namespace sphflood::io::detail {

struct GpkgField {
  const char* name;
  OGRFieldType type;
  OGRFieldSubType subtype = OFSTNone;
};

// Adds `fields` to `layer`; false when OGR refuses one.
template <std::size_t N>
bool add_fields(OGRLayer& layer, const GpkgField (&fields)[N]) {
  for (const GpkgField& f : fields) {
    OGRFieldDefn defn(f.name, f.type);
    defn.SetSubType(f.subtype);
    if (layer.CreateField(&defn) != OGRERR_NONE) return false;
  }
  return true;
}

// A real field, NULL where the value is NaN (never reached) or `valid` is false (dry).
void set_real_or_null(OGRFeature& feature, const char* name, double value, bool valid = true);

// The spatial reference of `crs_wkt` in x/y order; false when the WKT is empty or unreadable.
bool import_crs(const std::string& crs_wkt, OGRSpatialReference& srs);

// Creates `path` through OGR's GPKG driver under a hidden temporary name, has `fill` write its
// layers into the empty dataset (false: failure), and renames the file when complete. Throws
// Error naming the file and `what` ("the gauges") on any failure; no partial file is left.
void write_geopackage(const std::filesystem::path& path, const std::string& what,
                      const std::function<bool(GDALDataset&)>& fill);

}  // namespace sphflood::io::detail
