// [[open_boundary]] tables and --inflow/--outflow flags: parsing, validation, the inward side, the record.
#include "sphflood/scene/open_boundaries.hpp"

#include <cmath>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "table_reader.hpp"

namespace sphflood::scene {
namespace fs = std::filesystem;
using boundaries::DischargeUnit;
using boundaries::OpenBoundary;
using boundaries::OpenBoundaryKind;
using boundaries::TimeSeries;
using detail::number_literal;
using detail::string_literal;
using detail::TableReader;

boundaries::TimeSeries SeriesSpec::to_series() const {
  return is_table() ? TimeSeries::read_csv(csv) : TimeSeries::constant(value);
}

namespace {

const std::vector<std::string> kKeys{"name",      "kind",           "line",          "inside", "depth", "velocity",
                                     "discharge", "discharge_unit", "concentration", "layers"};

constexpr const char* kLineExample = "line = [[500000.0, 4400000.0], [500000.0, 4400200.0]]";

SeriesSpec read_series(const TableReader& r, const std::string& key, const std::string& unit, const fs::path& base) {
  SeriesSpec s;
  if (!r.has(key)) return s;
  s.given = true;
  if (r.is_string(key)) {
    const fs::path file = r.string(key, "\"" + key + ".csv\"");
    s.csv = file.is_relative() ? (base / file).lexically_normal() : file;
    std::error_code ec;
    if (!fs::exists(s.csv, ec))
      r.fail_at(key, "the hydrograph '" + s.csv.string() + "' does not exist (a CSV of time_s, value in " + unit +
                         "; relative paths are read from the scene's folder)");
  } else {
    s.value = r.number(key, unit);
  }
  return s;
}

// The spec as a boundary in map coordinates, for validation of the data (names it).
OpenBoundary data_of(const OpenBoundarySpec& s) {
  OpenBoundary b;
  b.name = s.name;
  b.kind = s.kind;
  b.start = s.start;
  b.end = s.end;
  b.layers = s.layers;
  b.discharge_unit = s.discharge_unit;
  if (s.depth.given) b.depth = s.depth.to_series();
  if (s.velocity.given) b.velocity = s.velocity.to_series();
  if (s.discharge.given) b.discharge = s.discharge.to_series();
  if (s.concentration.given) b.concentration = s.concentration.to_series();
  return b;
}

void check(const OpenBoundarySpec& s) {
  try {
    data_of(s).validate(0.0, 0.0);
  } catch (const InputError& e) {
    throw InputError(s.origin + ": " + e.what());
  }
}

OpenBoundarySpec read_boundary(const TableReader& r, const std::string& default_name, const fs::path& base) {
  r.reject_unknown(kKeys,
                   "an [[open_boundary]] takes name, kind, line, inside, depth, velocity, discharge, "
                   "discharge_unit, concentration, layers");
  OpenBoundarySpec s;
  s.origin = r.where();
  s.name = r.has("name") ? r.string("name", "\"river inlet\"") : default_name;
  if (!r.has("kind")) r.fail("has no kind; add kind = \"inflow\" or kind = \"outflow\"");
  const std::string kind = r.string("kind", "\"inflow\"");
  if (kind == "inflow")
    s.kind = OpenBoundaryKind::kInflow;
  else if (kind == "outflow")
    s.kind = OpenBoundaryKind::kOutflow;
  else
    r.fail_at("kind", "is \"" + kind + "\"; it must be \"inflow\" or \"outflow\"");
  if (!r.has("line")) r.fail(std::string("has no line; add its two end points in the DEM's map coordinates: ") + kLineExample);
  const std::vector<Vec2> line = r.points("line", 2, kLineExample);
  if (line.size() != 2)
    r.fail_at("line", "has " + std::to_string(line.size()) +
                          " points; an open boundary is one straight segment (write one table per segment): " +
                          kLineExample);
  s.start = line[0];
  s.end = line[1];
  if (s.start == s.end) r.fail_at("line", "has both ends at the same point; give two distinct end points");
  if (r.has("inside")) s.inside = r.point("inside", "inside = [500050.0, 4400100.0]");
  s.depth = read_series(r, "depth", "m", base);
  s.velocity = read_series(r, "velocity", "m/s", base);
  s.discharge = read_series(r, "discharge", "m^3/s", base);
  s.concentration = read_series(r, "concentration", "kg/m^3", base);
  if (r.has("discharge_unit")) {
    const std::string unit = r.string("discharge_unit", "\"total\"");
    if (unit == "total")
      s.discharge_unit = DischargeUnit::kTotal;
    else if (unit == "per_width")
      s.discharge_unit = DischargeUnit::kPerWidth;
    else
      r.fail_at("discharge_unit", "is \"" + unit + "\"; it must be \"total\" (m^3/s over the line) or \"per_width\" (m^2/s)");
    if (!s.discharge.given) r.fail_at("discharge_unit", "is given but there is no discharge");
  }
  if (r.has("layers")) s.layers = static_cast<int>(r.integer("layers", 1, 8));
  if (s.concentration.given && s.kind == OpenBoundaryKind::kOutflow)
    r.fail_at("concentration", "applies to an inflow only (an outflow carries the concentration that reaches it)");
  check(s);
  return s;
}

std::string describe(const OpenBoundarySpec& s) {
  return s.name == s.origin ? s.name : "open boundary '" + s.name + "' (" + s.origin + ")";
}

}  // namespace

std::vector<OpenBoundarySpec> load_open_boundaries(const fs::path& scene_file) {
  return detail::read_array_of_tables<OpenBoundarySpec>(
      scene_file, "open_boundary", [&](const detail::LocatedTable& t, int k) {
        return read_boundary(TableReader(*t.table, t.where), "open boundary " + std::to_string(k),
                             scene_file.parent_path());
      });
}

OpenBoundarySpec parse_inflow_flag(const std::string& text) {
  const std::string usage = "--inflow '" + text +
                            "': expected x0,y0,x1,y1,Q or x0,y0,x1,y1,Q,C (the line's end points in map "
                            "coordinates, m; discharge Q in m^3/s; inflow concentration C in kg/m^3), e.g. "
                            "--inflow 500000,4400000,500000,4400200,35";
  const auto v = detail::parse_number_list(text, usage, {"x0", "y0", "x1", "y1", "Q", "C"}, 5);
  OpenBoundarySpec s;
  s.name = s.origin = "--inflow " + text;
  s.kind = OpenBoundaryKind::kInflow;
  s.start = Vec2(v[0], v[1]);
  s.end = Vec2(v[2], v[3]);
  if (s.start == s.end) throw InputError(usage + " (both ends are the same point)");
  s.discharge = {true, v[4], {}};
  if (v.size() > 5) s.concentration = {true, v[5], {}};
  check(s);
  return s;
}

OpenBoundarySpec parse_outflow_flag(const std::string& text) {
  const std::string usage = "--outflow '" + text +
                            "': expected x0,y0,x1,y1 (a free outflow) or x0,y0,x1,y1,D (holding depth D, m), end "
                            "points in map coordinates, e.g. --outflow 501000,4400000,501000,4400200";
  const auto v = detail::parse_number_list(text, usage, {"x0", "y0", "x1", "y1", "D"}, 4);
  OpenBoundarySpec s;
  s.name = s.origin = "--outflow " + text;
  s.kind = OpenBoundaryKind::kOutflow;
  s.start = Vec2(v[0], v[1]);
  s.end = Vec2(v[2], v[3]);
  if (s.start == s.end) throw InputError(usage + " (both ends are the same point)");
  if (v.size() > 4) s.depth = {true, v[4], {}};
  check(s);
  return s;
}

OpenBoundary resolve_open_boundary(const OpenBoundarySpec& spec, const terrain::GeoReference& dem,
                                   const std::function<bool(const Vec2&)>& in_domain, double probe) {
  OpenBoundary b = data_of(spec);
  b.start = dem.to_local(spec.start);
  b.end = dem.to_local(spec.end);
  const auto e = dem.extent();
  const Vec2 mid = 0.5 * (spec.start + spec.end);
  const auto map_text = [](const Vec2& p) {
    return "(" + text::format_number(p.x(), 12) + ", " + text::format_number(p.y(), 12) + ")";
  };
  if (b.length() < probe)
    throw InputError(describe(spec) + ": the line is " + text::format_number(b.length()) +
                     " m long, shorter than the particle spacing " + text::format_number(probe) +
                     " m; draw it across the whole river section");
  if (mid.x() < e[0] || mid.x() > e[2] || mid.y() < e[1] || mid.y() > e[3])
    throw InputError(describe(spec) + ": the line's midpoint " + map_text(mid) + " lies outside the DEM extent " +
                     map_text(Vec2(e[0], e[1])) + " - " + map_text(Vec2(e[2], e[3])) +
                     " (swapped x and y, or coordinates in another CRS?)");
  bool flip = false;
  if (spec.inside) {
    const Vec2 p = dem.to_local(*spec.inside) - b.start;
    const double side = b.tangent().x() * p.y() - b.tangent().y() * p.x();
    if (std::abs(side) < 1e-9 * b.length())
      throw InputError(describe(spec) + ": the inside point " + map_text(*spec.inside) +
                       " lies on the line; move it into the domain");
    flip = side < 0.0;
  } else {
    // Count domain hits at 5 stations along the line, 1..40 probe steps out on either side.
    int left = 0, right = 0;
    const Vec2 n = b.normal();
    for (int s = 0; s < 5; ++s) {
      const Vec2 foot = b.start + (0.1 + 0.2 * s) * (b.end - b.start);
      for (int k = 1; k <= 40; ++k) {
        left += in_domain(foot + k * probe * n) ? 1 : 0;
        right += in_domain(foot - k * probe * n) ? 1 : 0;
      }
    }
    if (left == right || 2 * std::min(left, right) > std::max(left, right))
      throw InputError(describe(spec) + ": cannot tell which side of the line is the domain (" +
                       std::to_string(left) + " and " + std::to_string(right) +
                       " of 200 probes on valid DEM cells on either side); add inside = [x, y], a map point "
                       "on the side the water flows in (inflow) or comes from (outflow)");
    flip = right > left;
  }
  if (flip) std::swap(b.start, b.end);
  return b;
}

std::string open_boundaries_to_toml(const std::vector<OpenBoundarySpec>& specs) {
  std::ostringstream out;
  const auto series = [&](const char* key, const SeriesSpec& s, const char* unit) {
    if (!s.given) return;
    if (s.is_table())
      out << key << " = " << string_literal(fs::absolute(s.csv).lexically_normal().string()) << "  # CSV, " << unit
          << '\n';
    else
      out << key << " = " << number_literal(s.value) << "  # " << unit << '\n';
  };
  for (const OpenBoundarySpec& s : specs) {
    out << "\n[[open_boundary]]  # from " << s.origin << '\n';
    out << "name = " << string_literal(s.name) << '\n';
    out << "kind = \"" << boundaries::to_string(s.kind) << "\"\n";
    out << "line = [[" << number_literal(s.start.x()) << ", " << number_literal(s.start.y()) << "], ["
        << number_literal(s.end.x()) << ", " << number_literal(s.end.y()) << "]]  # m, map\n";
    if (s.inside)
      out << "inside = [" << number_literal(s.inside->x()) << ", " << number_literal(s.inside->y()) << "]  # m, map\n";
    series("depth", s.depth, "m");
    series("velocity", s.velocity, "m/s, normal, into the domain");
    series("discharge", s.discharge, s.discharge_unit == DischargeUnit::kTotal ? "m^3/s" : "m^2/s");
    if (s.discharge.given)
      out << "discharge_unit = \"" << (s.discharge_unit == DischargeUnit::kTotal ? "total" : "per_width") << "\"\n";
    series("concentration", s.concentration, "kg/m^3");
    out << "layers = " << s.layers << '\n';
  }
  return out.str();
}

}  // namespace sphflood::scene
