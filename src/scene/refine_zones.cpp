// [[refine_zone]] tables: parsing, validation, map-to-local resolution, the record.
#include "sphflood/scene/refine_zones.hpp"

#include <algorithm>
#include <sstream>
#include <toml++/toml.h>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "table_reader.hpp"

namespace sphflood::scene {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kZoneKeys{"name", "polygon", "mask", "h_m"};

RefineZoneSpec read_zone(const toml::table& table, const std::string& where, const std::string& default_name,
                         const fs::path& base) {
  const detail::TableReader r(table, where);
  r.reject_unknown(kZoneKeys, "a [[refine_zone]] takes polygon | mask, h_m and name");
  RefineZoneSpec z;
  z.origin = where;
  z.name = r.has("name") ? r.string("name", "\"floodplain\"") : default_name;
  const bool polygon = r.has("polygon"), mask = r.has("mask");
  if (polygon == mask)
    r.fail(std::string(polygon ? "has both a polygon and a mask" : "has no region") +
           "; give polygon = [[x1, y1], [x2, y2], [x3, y3]] (map coordinates in the DEM's CRS) or "
           "mask = \"zone.tif\" (cells > 0 are inside)");
  if (polygon) {
    z.polygon = r.points("polygon", 3, "polygon = [[500000.0, 4400000.0], [500100.0, 4400000.0], [500050.0, 4400080.0]]",
                         "vertex", "vertices");
    if (z.polygon.size() > 3 && z.polygon.front() == z.polygon.back()) z.polygon.pop_back();
    double twice_area = 0.0;
    for (std::size_t k = 0, l = z.polygon.size() - 1; k < z.polygon.size(); l = k++)
      twice_area += z.polygon[l].x() * z.polygon[k].y() - z.polygon[l].y() * z.polygon[k].x();
    if (twice_area == 0.0) r.fail_at("polygon", "has zero area: its vertices are collinear");
  } else {
    const fs::path file = r.string("mask", "\"zone.tif\"");
    z.mask = file.is_relative() ? (base / file).lexically_normal() : file;
  }
  if (!r.has("h_m"))
    r.fail("has no h_m; add h_m = <m>, the smoothing length that particles inside must not exceed");
  z.h = r.number("h_m", "m");
  if (!(z.h > 0.0)) r.fail_at("h_m", "= " + text::format_number(z.h) + " m must be > 0");
  return z;
}

}  // namespace

std::vector<RefineZoneSpec> load_refine_zones(const fs::path& scene_file) {
  return detail::read_array_of_tables<RefineZoneSpec>(
      scene_file, "refine_zone", [&](const detail::LocatedTable& t, int k) {
        return read_zone(*t.table, t.where, "refine_zone " + std::to_string(k), scene_file.parent_path());
      });
}

std::vector<refine::RefinementZone> resolve_refine_zones(const std::vector<RefineZoneSpec>& specs,
                                                         const terrain::GeoReference& dem,
                                                         const ZoneMaskReader& read_mask) {
  std::vector<refine::RefinementZone> zones;
  for (const auto& s : specs) {
    if (s.polygon.empty()) {
      try {
        zones.push_back({read_mask(s.mask), s.h});
      } catch (const InputError& e) {
        throw InputError(s.origin + ": refine_zone \"" + s.name + "\": " + e.what());
      }
      continue;
    }
    transport::Polygon p;
    for (const Vec2& v : s.polygon) p.vertices.push_back(dem.to_local(v));
    zones.push_back({p, s.h});
  }
  return zones;
}

refine::RefinementSettings refinement_settings(const Scene& sc, const terrain::GeoReference& geo,
                                               const std::vector<RefineZoneSpec>& specs,
                                               const ZoneMaskReader& read_mask) {
  refine::RefinementSettings r;
  r.enabled = sc.boolean("refine.enabled");
  r.criterion = refine::split_criterion_from_name(sc.string("refine.criterion"));
  r.pattern = refine::split_pattern_from_name(sc.string("refine.pattern"));
  r.factor = sc.number("refine.factor");
  r.h_max = sc.number("refine.h_max_m");
  r.shallowness = sc.number("refine.shallowness");
  r.depth_min = sc.number("refine.depth_min_m");
  r.merge = sc.boolean("refine.merge");
  r.merge_factor = sc.number("refine.merge_factor");
  r.max_particles = static_cast<std::size_t>(sc.integer("refine.max_particles"));
  std::stringstream boxes(sc.string("refine.zones"));
  std::string item;
  while (std::getline(boxes, item, ';')) {
    if (item.find_first_not_of(' ') == std::string::npos) continue;
    const auto v = detail::parse_number_list(
        item, "refine.zones = \"" + item + "\" is not \"X0,Y0,X1,Y1,H\" (numbers in the DEM's map units)",
        {"X0", "Y0", "X1", "Y1", "H"}, 5);
    const Vec2 a = geo.to_local(Vec2(std::min(v[0], v[2]), std::min(v[1], v[3])));
    const Vec2 b = geo.to_local(Vec2(std::max(v[0], v[2]), std::max(v[1], v[3])));
    r.zones.push_back({transport::Polygon{{a, Vec2(b.x(), a.y()), b, Vec2(a.x(), b.y())}}, v[4]});
  }
  const auto tables = resolve_refine_zones(specs, geo, read_mask);
  r.zones.insert(r.zones.end(), tables.begin(), tables.end());
  if (r.enabled) r.validate();
  return r;
}

std::string refine_zones_to_toml(const std::vector<RefineZoneSpec>& specs) {
  std::ostringstream out;
  for (const auto& s : specs) {
    out << "\n[[refine_zone]]\n";
    out << "name = " << detail::string_literal(s.name) << "\n";
    if (s.polygon.empty()) {
      out << "mask = " << detail::string_literal(fs::absolute(s.mask).string()) << "\n";
    } else {
      out << "polygon = [";
      for (std::size_t k = 0; k < s.polygon.size(); ++k)
        out << (k ? ", " : "") << "[" << detail::number_literal(s.polygon[k].x()) << ", "
            << detail::number_literal(s.polygon[k].y()) << "]";
      out << "]\n";
    }
    out << "h_m = " << detail::number_literal(s.h) << "\n";
  }
  return out.str();
}

}  // namespace sphflood::scene
