// gauges.gpkg through OGR: the points, then their time series, in one transaction.
#include "sphflood/io/gauge_geopackage.hpp"

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <memory>

#include "geopackage_support.hpp"

namespace sphflood::io {
namespace fs = std::filesystem;

namespace {

using detail::GpkgField;
using detail::set_real_or_null;

const GpkgField kGaugeFields[] = {{"name", OFTString},
                                  {"bed_m", OFTReal},
                                  {"max_level_m", OFTReal},
                                  {"max_concentration_kg_m3", OFTReal},
                                  {"arrival_time_s", OFTReal},
                                  {"flood_arrival_time_s", OFTReal}};
const GpkgField kSeriesFields[] = {{"gauge_fid", OFTInteger64},     {"gauge", OFTString},
                                   {"time_s", OFTReal},             {"wet", OFTInteger, OFSTBoolean},
                                   {"depth_m", OFTReal},            {"speed_m_s", OFTReal},
                                   {"concentration_kg_m3", OFTReal}};

// The gauges layer and the series table into an open, empty dataset; false on any failure.
bool add_real_field(OGRLayer& layer, const std::string& name) {
  OGRFieldDefn defn(name.c_str(), OFTReal);
  return layer.CreateField(&defn) == OGRERR_NONE;
}

bool write_layers(GDALDataset& ds, const std::string& crs_wkt, const std::vector<GaugePoint>& gauges,
                  const std::vector<std::string>& species) {
  OGRSpatialReference srs;
  const bool has_crs = detail::import_crs(crs_wkt, srs);
  OGRLayer* points = ds.CreateLayer("gauges", has_crs ? &srs : nullptr, wkbPoint, nullptr);
  const char* attributes_only[] = {"ASPATIAL_VARIANT=GPKG_ATTRIBUTES", nullptr};
  OGRLayer* series = ds.CreateLayer("gauge_series", nullptr, wkbNone, const_cast<char**>(attributes_only));
  if (!points || !series || !detail::add_fields(*points, kGaugeFields) || !detail::add_fields(*series, kSeriesFields))
    return false;
  std::vector<std::string> max_fields, series_fields;
  for (const std::string& name : species) {
    max_fields.push_back("max_concentration_" + name + "_kg_m3");
    series_fields.push_back("concentration_" + name + "_kg_m3");
    if (!add_real_field(*points, max_fields.back()) || !add_real_field(*series, series_fields.back())) return false;
  }
  if (ds.StartTransaction() != OGRERR_NONE) return false;
  for (const GaugePoint& g : gauges) {
    OGRFeature point(points->GetLayerDefn());
    point.SetField("name", g.name.c_str());
    set_real_or_null(point, "bed_m", g.bed);
    set_real_or_null(point, "max_level_m", g.max_level);
    set_real_or_null(point, "max_concentration_kg_m3", g.max_conc);
    set_real_or_null(point, "arrival_time_s", g.arrival);
    set_real_or_null(point, "flood_arrival_time_s", g.flood_arrival);
    for (std::size_t q = 0; q < max_fields.size() && q < g.species_max.size(); ++q)
      set_real_or_null(point, max_fields[q].c_str(), g.species_max[q]);
    point.SetGeometry(std::make_unique<OGRPoint>(g.x, g.y).get());
    if (points->CreateFeature(&point) != OGRERR_NONE) return false;
    for (const GaugeSeriesRow& r : g.rows) {
      OGRFeature row(series->GetLayerDefn());
      row.SetField("gauge_fid", static_cast<GIntBig>(point.GetFID()));
      row.SetField("gauge", g.name.c_str());
      row.SetField("time_s", r.t);
      row.SetField("wet", r.wet ? 1 : 0);
      set_real_or_null(row, "depth_m", r.depth, r.wet);
      set_real_or_null(row, "speed_m_s", r.speed, r.wet);
      set_real_or_null(row, "concentration_kg_m3", r.conc, r.wet);
      for (std::size_t q = 0; q < series_fields.size() && q < r.species_conc.size(); ++q)
        set_real_or_null(row, series_fields[q].c_str(), r.species_conc[q], r.wet);
      if (series->CreateFeature(&row) != OGRERR_NONE) return false;
    }
  }
  return ds.CommitTransaction() == OGRERR_NONE;
}

}  // namespace

void write_gauge_geopackage(const fs::path& path, const std::string& crs_wkt, const std::vector<GaugePoint>& gauges,
                            const std::vector<std::string>& species) {
  detail::write_geopackage(path, "the gauges",
                           [&](GDALDataset& ds) { return write_layers(ds, crs_wkt, gauges, species); });
}

}  // namespace sphflood::io
