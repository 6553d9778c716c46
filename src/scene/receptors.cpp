// [[receptor]] tables and the --receptor flag: parsing, validation, the record.
#include "sphflood/scene/receptors.hpp"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "table_reader.hpp"

namespace sphflood::scene {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kReceptorKeys{"name", "x", "y", "radius", "polygon", "threshold_kg_m3", "thresholds"};
const char* const kReceptorHelp =
    "a [[receptor]] takes name, x, y (and radius) | polygon, threshold_kg_m3, thresholds = {species = kg/m3}";

ReceptorSpec read_receptor(const toml::table& table, const std::string& where) {
  const detail::TableReader r(table, where);
  r.reject_unknown(kReceptorKeys, kReceptorHelp);
  ReceptorSpec s;
  s.origin = where;
  if (!r.has("name")) r.fail("has no name; add name = \"intake\" (it names the receptor in receptors.csv)");
  s.name = r.string("name", "\"intake\"");
  const bool point = r.has("x") || r.has("y"), polygon = r.has("polygon");
  if (point == polygon)
    r.fail(std::string(point ? "has both x, y and a polygon" : "has no place") +
           "; give x, y (a point), x, y, radius (a disc) or polygon = [[x1, y1], [x2, y2], [x3, y3]] "
           "(map coordinates in the DEM's CRS)");
  if (point) {
    if (!r.has("x") || !r.has("y")) r.fail("needs both x and y (map coordinates in the DEM's CRS, m)");
    s.centre = Vec2(r.number("x", "m"), r.number("y", "m"));
    s.shape = ReceptorShape::kPoint;
    if (r.has("radius")) {
      s.shape = ReceptorShape::kDisc;
      s.radius = r.number("radius", "m");
      if (!(s.radius > 0.0)) r.fail_at("radius", "= " + text::format_number(s.radius) + " m must be > 0");
    }
  } else {
    if (r.has("radius")) r.fail_at("radius", "belongs to a disc (x, y, radius), not to a polygon");
    s.shape = ReceptorShape::kPolygon;
    s.polygon = r.points("polygon", 3, "polygon = [[500000.0, 4400000.0], [500100.0, 4400000.0], [500050.0, 4400080.0]]",
                         "vertex", "vertices");
    if (s.polygon.size() > 3 && s.polygon.front() == s.polygon.back()) s.polygon.pop_back();
    double twice_area = 0.0;
    for (std::size_t k = 0, l = s.polygon.size() - 1; k < s.polygon.size(); l = k++)
      twice_area += s.polygon[l].x() * s.polygon[k].y() - s.polygon[l].y() * s.polygon[k].x();
    if (twice_area == 0.0) r.fail_at("polygon", "has zero area: its vertices are collinear");
  }
  if (r.has("threshold_kg_m3")) {
    s.threshold = r.number("threshold_kg_m3", "kg/m^3");
    if (!(s.threshold > 0.0))
      r.fail_at("threshold_kg_m3", "= " + text::format_number(s.threshold) + " kg/m^3 must be > 0");
  }
  if (r.has("thresholds")) {
    const toml::table* per = table["thresholds"].as_table();
    if (!per || per->empty())
      r.fail_at("thresholds", "must be a table of [[pollutant]] names and concentrations, e.g. thresholds = "
                              "{ammonia = 0.5, nitrate = 11.3} (kg/m^3)");
    for (const auto& [key, value] : *per) {
      const auto c = value.value<double>();
      if (!c || !(*c > 0.0) || !std::isfinite(*c))
        r.fail_at("thresholds", "'" + std::string(key.str()) + "' must be a number > 0 (kg/m^3)");
      s.species_thresholds[std::string(key.str())] = *c;
    }
  }
  return s;
}

}  // namespace

std::vector<ReceptorSpec> load_receptors(const fs::path& scene_file) {
  return detail::read_array_of_tables<ReceptorSpec>(
      scene_file, "receptor", [](const detail::LocatedTable& t, int) { return read_receptor(*t.table, t.where); });
}

ReceptorSpec parse_receptor_flag(const std::string& text_value) {
  const std::string usage = "--receptor '" + text_value +
                            "': expected NAME,X,Y or NAME,X,Y,THRESHOLD (map coordinates in m, the "
                            "threshold in kg/m^3), e.g. --receptor intake,500250,4400100,0.05";
  const auto comma = text_value.find(',');
  std::string name = text_value.substr(0, comma);
  name.erase(0, name.find_first_not_of(" \t"));
  name.erase(name.find_last_not_of(" \t") + 1);
  if (comma == std::string::npos || name.empty()) throw InputError(usage + " (no name before the first comma)");
  const auto values = detail::parse_number_list(text_value.substr(comma + 1), usage, {"X", "Y", "THRESHOLD"}, 2);
  ReceptorSpec s;
  s.name = name;
  s.origin = "--receptor " + text_value;
  s.shape = ReceptorShape::kPoint;
  s.centre = Vec2(values[0], values[1]);
  if (values.size() == 3) {
    s.threshold = values[2];
    if (!(s.threshold > 0.0))
      throw InputError(usage + " (THRESHOLD = " + text::format_number(s.threshold) + " kg/m^3 must be > 0)");
  }
  return s;
}

void resolve_receptor_thresholds(std::vector<ReceptorSpec>& specs, double arrival_threshold,
                                 const std::vector<std::string>& species) {
  std::set<std::string> names;
  std::string known;
  for (const auto& name : species) known += (known.empty() ? "" : ", ") + name;
  for (auto& s : specs) {
    if (!names.insert(s.name).second)
      throw InputError(s.origin + ": a second receptor is named '" + s.name + "'; give each receptor its own name");
    if (std::isnan(s.threshold)) s.threshold = arrival_threshold;
    for (const auto& [name, c] : s.species_thresholds)
      if (std::find(species.begin(), species.end(), name) == species.end())
        throw InputError(s.origin + ": receptor '" + s.name + "' has a threshold for '" + name +
                         "', which is no [[pollutant]] of the scene" +
                         (known.empty() ? std::string("; add the [[pollutant]] table or use threshold_kg_m3")
                                        : " (they are: " + known + ")"));
  }
}

std::string receptors_to_toml(const std::vector<ReceptorSpec>& specs) {
  std::ostringstream out;
  for (const auto& s : specs) {
    out << "\n[[receptor]]\n";
    out << "name = " << detail::string_literal(s.name) << "\n";
    if (s.shape == ReceptorShape::kPolygon) {
      out << "polygon = [";
      for (std::size_t k = 0; k < s.polygon.size(); ++k)
        out << (k ? ", " : "") << "[" << detail::number_literal(s.polygon[k].x()) << ", "
            << detail::number_literal(s.polygon[k].y()) << "]";
      out << "]\n";
    } else {
      out << "x = " << detail::number_literal(s.centre.x()) << "\n";
      out << "y = " << detail::number_literal(s.centre.y()) << "\n";
      if (s.shape == ReceptorShape::kDisc) out << "radius = " << detail::number_literal(s.radius) << "\n";
    }
    if (!std::isnan(s.threshold)) out << "threshold_kg_m3 = " << detail::number_literal(s.threshold) << "\n";
    if (!s.species_thresholds.empty()) {
      out << "thresholds = {";
      bool first = true;
      for (const auto& [name, c] : s.species_thresholds) {
        out << (first ? "" : ", ") << name << " = " << detail::number_literal(c);
        first = false;
      }
      out << "}  # kg/m^3\n";
    }
  }
  return out.str();
}

}  // namespace sphflood::scene
