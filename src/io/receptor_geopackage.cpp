// receptors.gpkg through OGR: the points, then their results per species, in one transaction.
#include "sphflood/io/receptor_geopackage.hpp"

#include <gdal_priv.h>
#include <ogrsf_frmts.h>

#include <algorithm>
#include <memory>

#include "geopackage_support.hpp"

namespace sphflood::io {
namespace fs = std::filesystem;

namespace {

using detail::GpkgField;
using detail::set_real_or_null;

const GpkgField kReceptorFields[] = {
    {"name", OFTString}, {"shape", OFTString}, {"area_m2", OFTReal}, {"reached", OFTInteger, OFSTBoolean}};
const GpkgField kResultFields[] = {{"receptor_fid", OFTInteger64},
                                   {"receptor", OFTString},
                                   {"species", OFTString},
                                   {"threshold_kg_m3", OFTReal},
                                   {"reached", OFTInteger, OFSTBoolean},
                                   {"first_above_s", OFTReal},
                                   {"peak_kg_m3", OFTReal},
                                   {"peak_time_s", OFTReal},
                                   {"back_below_s", OFTReal},
                                   {"duration_above_s", OFTReal},
                                   {"dose_kg_s_m3", OFTReal}};

// The receptors layer and the results table into an open, empty dataset; false on any failure.
bool write_layers(GDALDataset& ds, const std::string& crs_wkt, const std::vector<ReceptorPoint>& receptors) {
  OGRSpatialReference srs;
  const bool has_crs = detail::import_crs(crs_wkt, srs);
  OGRLayer* points = ds.CreateLayer("receptors", has_crs ? &srs : nullptr, wkbPoint, nullptr);
  const char* attributes_only[] = {"ASPATIAL_VARIANT=GPKG_ATTRIBUTES", nullptr};
  OGRLayer* results = ds.CreateLayer("receptor_results", nullptr, wkbNone, const_cast<char**>(attributes_only));
  if (!points || !results || !detail::add_fields(*points, kReceptorFields) ||
      !detail::add_fields(*results, kResultFields))
    return false;
  if (ds.StartTransaction() != OGRERR_NONE) return false;
  for (const ReceptorPoint& r : receptors) {
    OGRFeature point(points->GetLayerDefn());
    point.SetField("name", r.name.c_str());
    point.SetField("shape", r.shape.c_str());
    set_real_or_null(point, "area_m2", r.area, r.area > 0.0);
    const bool any = std::any_of(r.results.begin(), r.results.end(), [](const auto& x) { return x.reached; });
    point.SetField("reached", any ? 1 : 0);
    point.SetGeometry(std::make_unique<OGRPoint>(r.x, r.y).get());
    if (points->CreateFeature(&point) != OGRERR_NONE) return false;
    for (const ReceptorResultRow& x : r.results) {
      OGRFeature row(results->GetLayerDefn());
      row.SetField("receptor_fid", static_cast<GIntBig>(point.GetFID()));
      row.SetField("receptor", r.name.c_str());
      row.SetField("species", x.species.c_str());
      row.SetField("threshold_kg_m3", x.threshold);
      row.SetField("reached", x.reached ? 1 : 0);
      set_real_or_null(row, "first_above_s", x.first_above);
      set_real_or_null(row, "peak_kg_m3", x.peak);
      set_real_or_null(row, "peak_time_s", x.peak_time);
      set_real_or_null(row, "back_below_s", x.back_below);
      set_real_or_null(row, "duration_above_s", x.duration);
      set_real_or_null(row, "dose_kg_s_m3", x.dose);
      if (results->CreateFeature(&row) != OGRERR_NONE) return false;
    }
  }
  return ds.CommitTransaction() == OGRERR_NONE;
}

}  // namespace

void write_receptor_geopackage(const fs::path& path, const std::string& crs_wkt,
                               const std::vector<ReceptorPoint>& receptors) {
  detail::write_geopackage(path, "the receptors", [&](GDALDataset& ds) { return write_layers(ds, crs_wkt, receptors); });
}

}  // namespace sphflood::io
