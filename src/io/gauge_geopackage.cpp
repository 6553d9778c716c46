// gauges.gpkg through OGR: the points, then their time series, in one transaction.
#include "sphflood/io/gauge_geopackage.hpp"

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <cmath>
#include <memory>

#include "sphflood/core/error.hpp"
#include "sphflood/io/gdal_session.hpp"

namespace sphflood::io {
namespace fs = std::filesystem;

namespace {

struct Field {
  const char* name;
  OGRFieldType type;
  OGRFieldSubType subtype = OFSTNone;
};

const Field kGaugeFields[] = {{"name", OFTString},
                              {"bed_m", OFTReal},
                              {"max_level_m", OFTReal},
                              {"max_concentration_kg_m3", OFTReal},
                              {"arrival_time_s", OFTReal},
                              {"flood_arrival_time_s", OFTReal}};
const Field kSeriesFields[] = {{"gauge_fid", OFTInteger64},     {"gauge", OFTString},
                               {"time_s", OFTReal},             {"wet", OFTInteger, OFSTBoolean},
                               {"depth_m", OFTReal},            {"speed_m_s", OFTReal},
                               {"concentration_kg_m3", OFTReal}};

template <std::size_t N>
bool add_fields(OGRLayer& layer, const Field (&fields)[N]) {
  for (const Field& f : fields) {
    OGRFieldDefn defn(f.name, f.type);
    defn.SetSubType(f.subtype);
    if (layer.CreateField(&defn) != OGRERR_NONE) return false;
  }
  return true;
}

// A real field, NULL where the value is NaN (never reached) or `valid` is false (dry).
void set_real(OGRFeature& feature, const char* name, double value, bool valid = true) {
  if (valid && !std::isnan(value))
    feature.SetField(name, value);
  else
    feature.SetFieldNull(feature.GetFieldIndex(name));
}

// The gauges layer and the series table into an open, empty dataset; false on any failure.
bool write_layers(GDALDataset& ds, const std::string& crs_wkt, const std::vector<GaugePoint>& gauges) {
  OGRSpatialReference srs;
  const bool has_crs = !crs_wkt.empty() && srs.importFromWkt(crs_wkt.c_str()) == OGRERR_NONE;
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRLayer* points = ds.CreateLayer("gauges", has_crs ? &srs : nullptr, wkbPoint, nullptr);
  const char* attributes_only[] = {"ASPATIAL_VARIANT=GPKG_ATTRIBUTES", nullptr};
  OGRLayer* series = ds.CreateLayer("gauge_series", nullptr, wkbNone, const_cast<char**>(attributes_only));
  if (!points || !series || !add_fields(*points, kGaugeFields) || !add_fields(*series, kSeriesFields)) return false;
  if (ds.StartTransaction() != OGRERR_NONE) return false;
  for (const GaugePoint& g : gauges) {
    OGRFeature point(points->GetLayerDefn());
    point.SetField("name", g.name.c_str());
    set_real(point, "bed_m", g.bed);
    set_real(point, "max_level_m", g.max_level);
    set_real(point, "max_concentration_kg_m3", g.max_conc);
    set_real(point, "arrival_time_s", g.arrival);
    set_real(point, "flood_arrival_time_s", g.flood_arrival);
    point.SetGeometry(std::make_unique<OGRPoint>(g.x, g.y).get());
    if (points->CreateFeature(&point) != OGRERR_NONE) return false;
    for (const GaugeSeriesRow& r : g.rows) {
      OGRFeature row(series->GetLayerDefn());
      row.SetField("gauge_fid", static_cast<GIntBig>(point.GetFID()));
      row.SetField("gauge", g.name.c_str());
      row.SetField("time_s", r.t);
      row.SetField("wet", r.wet ? 1 : 0);
      set_real(row, "depth_m", r.depth, r.wet);
      set_real(row, "speed_m_s", r.speed, r.wet);
      set_real(row, "concentration_kg_m3", r.conc, r.wet);
      if (series->CreateFeature(&row) != OGRERR_NONE) return false;
    }
  }
  return ds.CommitTransaction() == OGRERR_NONE;
}

}  // namespace

void write_gauge_geopackage(const fs::path& path, const std::string& crs_wkt, const std::vector<GaugePoint>& gauges) {
  detail::ensure_gdal_registered();
  detail::GdalErrorCapture capture;
  // The temporary keeps the .gpkg extension, which the driver expects.
  const fs::path temporary = path.parent_path() / ("." + path.stem().string() + ".partial.gpkg");
  const auto fail = [&](const std::string& what) {
    std::error_code ec;
    fs::remove(temporary, ec);
    throw Error(ExitCode::kBadInput, "cannot write " + path.string() + ": " + what +
                                         (capture.last_message().empty() ? "" : " (" + capture.last_message() + ")"));
  };
  std::error_code ec;
  fs::remove(temporary, ec);
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName("GPKG");
  if (!driver) fail("GDAL has no GPKG driver");
  {
    const detail::DatasetPtr ds(driver->Create(temporary.c_str(), 0, 0, 0, GDT_Unknown, nullptr));
    if (!ds) fail("GDAL could not create the file");
    if (!write_layers(*ds, crs_wkt, gauges)) fail("OGR could not write the gauges");
  }
  if (CPLGetLastErrorType() >= CE_Failure) fail("GDAL reported an error while writing");
  fs::rename(temporary, path, ec);
  if (ec) fail("rename from the temporary file failed: " + ec.message());
}

}  // namespace sphflood::io
