// The GeoPackage writers' common parts: NULL fields, the CRS, the write-then-rename.
#include "geopackage_support.hpp"

#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/io/gdal_session.hpp"

namespace sphflood::io::detail {
namespace fs = std::filesystem;

void set_real_or_null(OGRFeature& feature, const char* name, double value, bool valid) {
  if (valid && !std::isnan(value))
    feature.SetField(name, value);
  else
    feature.SetFieldNull(feature.GetFieldIndex(name));
}

bool import_crs(const std::string& crs_wkt, OGRSpatialReference& srs) {
  const bool ok = !crs_wkt.empty() && srs.importFromWkt(crs_wkt.c_str()) == OGRERR_NONE;
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return ok;
}

void write_geopackage(const fs::path& path, const std::string& what, const std::function<bool(GDALDataset&)>& fill) {
  ensure_gdal_registered();
  GdalErrorCapture capture;
  // The temporary keeps the .gpkg extension, which the driver expects.
  const fs::path temporary = path.parent_path() / ("." + path.stem().string() + ".partial.gpkg");
  const auto fail = [&](const std::string& why) {
    std::error_code ec;
    fs::remove(temporary, ec);
    throw Error(ExitCode::kBadInput, "cannot write " + path.string() + ": " + why +
                                         (capture.last_message().empty() ? "" : " (" + capture.last_message() + ")"));
  };
  std::error_code ec;
  fs::remove(temporary, ec);
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GPKG");
  if (!driver) fail("GDAL has no GPKG driver");
  {
    const DatasetPtr ds(driver->Create(temporary.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
    if (!ds) fail("GDAL could not create the file");
    if (!fill(*ds)) fail("OGR could not write " + what);
  }
  if (CPLGetLastErrorType() >= CE_Failure) fail("GDAL reported an error while writing");
  fs::rename(temporary, path, ec);
  if (ec) fail("rename from the temporary file failed: " + ec.message());
}

}  // namespace sphflood::io::detail
