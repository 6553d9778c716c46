// [[source]] tables and --source flags: parsing, validation, map-to-local resolution, the record.
#include "sphflood/scene/sources.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <optional>
#include <sstream>
#include <toml++/toml.h>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "table_reader.hpp"

namespace sphflood::scene {
namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kSourceKeys{"name",  "x",   "y",   "radius",          "polygon",         "mask",
                                           "c0",    "rate", "start", "end", "spill_volume_m3", "spill_rate_m3_s",
                                           "spill_duration_s", "pollutant"};

constexpr const char* kShapeHelp =
    "give x, y and radius (a disc), polygon = [[x1, y1], [x2, y2], [x3, y3]], or mask = "
    "\"file.tif\"";

using detail::number_literal;
using detail::string_literal;
using detail::TableReader;

// The polygon of a [[source]]: at least 3 vertices, an explicit closing vertex dropped, not
// degenerate.
std::vector<Vec2> polygon_vertices(const TableReader& r) {
  const std::string example = "polygon = [[500000.0, 4400000.0], [500100.0, 4400000.0], [500050.0, 4400080.0]]";
  std::vector<Vec2> v = r.points("polygon", 3, example, "vertex", "vertices");
  if (v.size() > 3 && v.front() == v.back()) v.pop_back();  // an explicitly closed ring
  double twice_area = 0.0;
  for (std::size_t k = 0, l = v.size() - 1; k < v.size(); l = k++)
    twice_area += v[l].x() * v[k].y() - v[l].y() * v[k].x();
  if (twice_area == 0.0) r.fail_at("polygon", "has zero area: its vertices are collinear");
  return v;
}

// The spill keys of a [[source]]: a disc's own liquid, a volume or a rate with its duration.
void read_spill(const TableReader& r, SourceSpec& s) {
  const bool volume = r.has("spill_volume_m3"), rate = r.has("spill_rate_m3_s");
  if (!volume && !rate) {
    if (r.has("spill_duration_s"))
      r.fail_at("spill_duration_s", "belongs to a spill rate: add spill_rate_m3_s = <m3/s>, or drop it");
    return;
  }
  if (volume && rate)
    r.fail("has both spill_volume_m3 and spill_rate_m3_s; a spill releases a volume at start or a rate over "
           "spill_duration_s: keep one");
  if (s.shape != SourceShape::kDisc)
    r.fail("is a spill (its own liquid) but not a disc; a spill needs x, y and radius");
  if (s.continuous)
    r.fail_at("rate", "(kg/s) adds pollutant to water already there; a spill's liquid carries c0 (kg/m^3): use c0");
  const auto positive = [&](const char* key, const std::string& unit) {
    const double v = r.number(key, unit);
    if (!(v > 0.0) || !std::isfinite(v))
      r.fail_at(key, "= " + text::format_number(v) + " " + unit + " must be a positive finite number");
    return v;
  };
  if (volume) {
    if (r.has("spill_duration_s"))
      r.fail_at("spill_duration_s", "belongs to a spill rate; a spill volume is released at start: drop it");
    s.spill_volume = positive("spill_volume_m3", "m3");
    return;
  }
  s.spill_rate = positive("spill_rate_m3_s", "m3/s");
  if (!r.has("spill_duration_s"))
    r.fail("has spill_rate_m3_s but no spill_duration_s; add spill_duration_s = <s> (how long the rate lasts)");
  s.spill_duration = positive("spill_duration_s", "s");
}

SourceSpec read_source(const toml::table& table, const std::string& where,
                       const std::string& default_name, const fs::path& base) {
  TableReader r(table, where);
  r.reject_unknown(kSourceKeys,
                   "a [[source]] takes x, y, radius | polygon | mask, c0 | rate, start, end, name, "
                   "spill_volume_m3 | spill_rate_m3_s with spill_duration_s, pollutant");

  SourceSpec s;
  s.origin = where;
  s.name = r.has("name") ? r.string("name", "\"outfall\"") : default_name;
  if (r.has("pollutant")) s.pollutant = r.string("pollutant", "\"ammonia\"");

  // The region: exactly one of disc, polygon, mask.
  const bool disc = r.has("x") || r.has("y") || r.has("radius");
  const int shapes = int(disc) + int(r.has("polygon")) + int(r.has("mask"));
  if (shapes == 0) r.fail("has no region; " + std::string(kShapeHelp));
  if (shapes > 1) {
    std::string found;
    if (disc) found += "a disc (x, y, radius)";
    if (r.has("polygon")) found += std::string(found.empty() ? "" : " and ") + "a polygon";
    if (r.has("mask")) found += std::string(found.empty() ? "" : " and ") + "a mask";
    r.fail("has " + found +
           "; a source has one region: keep one, or write one [[source]] per region");
  }
  if (disc) {
    s.shape = SourceShape::kDisc;
    if (!r.has("x") || !r.has("y"))
      r.fail(
          std::string("a disc needs both x and y (map coordinates of its centre, m, in the DEM's "
                      "CRS); ") +
          (r.has("x")   ? "add y"
           : r.has("y") ? "add x"
                        : "add x and y"));
    if (!r.has("radius"))
      r.fail(
          "has x and y but no radius; add radius = <m> (the disc's radius in m), or use polygon "
          "or mask for other shapes");
    s.centre = Vec2(r.number("x", "m"), r.number("y", "m"));
    s.radius = r.number("radius", "m");
    if (!(s.radius > 0.0))
      r.fail_at("radius",
          "= " + text::format_number(s.radius) + " m must be > 0; give the disc's radius in m");
  } else if (r.has("polygon")) {
    s.shape = SourceShape::kPolygon;
    s.polygon = polygon_vertices(r);
  } else {
    s.shape = SourceShape::kMask;
    const fs::path mask = r.string("mask", "\"spill_area.tif\"");
    s.mask = mask.is_relative() ? (base / mask).lexically_normal() : mask;
  }

  // The release: c0 (instantaneous) or rate (continuous).
  if (r.has("c0") && r.has("rate"))
    r.fail(
        "has both c0 (instantaneous, kg/m^3) and rate (continuous, kg/s); keep one, or write two "
        "[[source]] tables");
  s.continuous = r.has("rate");
  if (s.continuous) {
    s.rate = r.number("rate", "kg/s");
    if (s.rate < 0.0)
      r.fail_at("rate",
          "= " + text::format_number(s.rate) + " kg/s must be >= 0 (sources only add pollutant)");
  } else {
    if (r.has("c0")) s.c0 = r.number("c0", "kg/m^3");
    if (s.c0 < 0.0)
      r.fail_at("c0",
          "= " + text::format_number(s.c0) + " kg/m^3 must be >= 0 (sources only add pollutant)");
    if (r.has("end"))
      r.fail_at("end",
          "applies only to a continuous source (rate = kg/s); an instantaneous c0 is released "
          "once, at start");
  }
  if (r.has("start")) s.start = r.number("start", "s");
  if (s.start < 0.0)
    r.fail_at("start",
              "= " + text::format_number(s.start) + " s must be >= 0 (the run starts at t = 0)");
  if (r.has("end")) {
    s.end = r.number("end", "s", true);
    if (s.end < s.start)
      r.fail_at("end",
                "= " + text::format_number(s.end) + " s is before start = " +
                    text::format_number(s.start) + " s; swap them (end >= start)");
  }
  read_spill(r, s);
  return s;
}

// Liang-Barsky: does the segment a-b meet the rectangle [x0, x1] x [y0, y1]?
bool segment_meets_rect(const Vec2& a, const Vec2& b, const std::array<double, 4>& r) {
  double t0 = 0.0, t1 = 1.0;
  const Vec2 d = b - a;
  const double p[4] = {-d.x(), d.x(), -d.y(), d.y()};
  const double q[4] = {a.x() - r[0], r[2] - a.x(), a.y() - r[1], r[3] - a.y()};
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0.0) {
      if (q[k] < 0.0) return false;
    } else {
      const double t = q[k] / p[k];
      if (p[k] < 0.0)
        t0 = std::max(t0, t);
      else
        t1 = std::min(t1, t);
      if (t0 > t1) return false;
    }
  }
  return true;
}

std::string map_point(const Vec2& p) {
  return "(" + text::format_number(p.x(), 12) + ", " + text::format_number(p.y(), 12) + ")";
}

}  // namespace

std::vector<SourceSpec> load_sources(const fs::path& scene_file) {
  return detail::read_array_of_tables<SourceSpec>(scene_file, "source", [&](const detail::LocatedTable& t, int k) {
    return read_source(*t.table, t.where, "source " + std::to_string(k), scene_file.parent_path());
  });
}

SourceSpec parse_source_flag(const std::string& text_value) {
  const std::string usage =
      "--source '" + text_value +
      "': expected x,y,r or x,y,r,c0 (map coordinates and radius in m, c0 in kg/m^3), e.g. "
      "--source 500100,4400050,25,2.0";
  std::vector<double> values = detail::parse_number_list(text_value, usage, {"x", "y", "r", "c0"}, 3);
  if (values.size() == 3) values.push_back(1.0);
  if (!(values[2] > 0.0))
    throw InputError(usage + " (r = " + text::format_number(values[2]) + " m must be > 0)");
  if (values[3] < 0.0)
    throw InputError(usage + " (c0 = " + text::format_number(values[3]) + " kg/m^3 must be >= 0)");
  SourceSpec s;
  s.name = "--source " + text_value;
  s.origin = "--source " + text_value;
  s.shape = SourceShape::kDisc;
  s.centre = Vec2(values[0], values[1]);
  s.radius = values[2];
  s.c0 = values[3];
  return s;
}

void apply_spill_flags(std::vector<SourceSpec>& flag_sources, const std::string& volume, const std::string& rate) {
  if (volume.empty() && rate.empty()) return;
  const std::string flag = volume.empty() ? "--spill-rate " + rate : "--spill-volume " + volume;
  if (flag_sources.size() != 1)
    throw InputError(flag + " is the liquid of one --source X,Y,R[,C0], but " + std::to_string(flag_sources.size()) +
                     " --source flags are given; give exactly one (several spills: [[source]] tables with "
                     "spill_volume_m3 or spill_rate_m3_s)");
  SourceSpec& source = flag_sources.front();
  if (!volume.empty() && !rate.empty())
    throw InputError("--spill-volume " + volume + " and --spill-rate " + rate +
                     ": give one (a volume released at t = 0, or a rate Q,T in m3/s over T s)");
  const auto positive = [](const std::string& text_value, const std::string& usage, const std::string& what) {
    const std::vector<double> v = detail::parse_number_list(text_value, usage, {what}, 1);
    if (!(v[0] > 0.0) || !std::isfinite(v[0]))
      throw InputError(usage + " (" + what + " = " + text::format_number(v[0]) + " must be > 0)");
    return v[0];
  };
  if (!volume.empty()) {
    source.spill_volume = positive(volume, "--spill-volume '" + volume + "': expected V, the volume in m3, e.g. --spill-volume 30", "V");
    return;
  }
  const std::string usage = "--spill-rate '" + rate +
                            "': expected Q,T (m3/s over T seconds), e.g. --spill-rate 0.5,600";
  const std::vector<double> v = detail::parse_number_list(rate, usage, {"Q", "T"}, 1);
  if (v.size() < 2) throw InputError(usage + " (the duration T is missing)");
  if (!(v[0] > 0.0) || !std::isfinite(v[0])) throw InputError(usage + " (Q = " + text::format_number(v[0]) + " m3/s must be > 0)");
  if (!(v[1] > 0.0) || !std::isfinite(v[1])) throw InputError(usage + " (T = " + text::format_number(v[1]) + " s must be > 0)");
  source.spill_rate = v[0];
  source.spill_duration = v[1];
}

boundaries::SpillRelease spill_release(const SourceSpec& s, const terrain::GeoReference& dem) {
  boundaries::SpillRelease r;
  r.name = s.name;
  r.centre = dem.to_local(s.centre);
  r.radius = s.radius;
  r.volume = s.spill_volume;
  r.rate = s.spill_rate;
  r.duration = s.spill_duration;
  r.start = s.start;
  r.c0 = s.c0;
  return r;
}

std::vector<transport::Source> resolve_sources(const std::vector<SourceSpec>& specs,
                                               const terrain::GeoReference& dem,
                                               const MaskReader& read_mask) {
  const auto e = dem.extent();
  const Vec2 lo = dem.to_local(Vec2(e[0], e[1]));
  const Vec2 hi = dem.to_local(Vec2(e[2], e[3]));
  const std::array<double, 4> rect{lo.x(), lo.y(), hi.x(), hi.y()};
  const std::string extent_text =
      "the DEM extent x " + text::format_number(e[0], 12) + " .. " + text::format_number(e[2], 12) +
      ", y " + text::format_number(e[1], 12) + " .. " + text::format_number(e[3], 12) +
      (dem.crs_name.empty() ? "" : " (" + dem.crs_name + ")");
  std::vector<transport::Source> out;
  for (const SourceSpec& s : specs) {
    const std::string who = s.origin + (s.name == s.origin ? "" : " (source '" + s.name + "')");
    const auto outside = [&](const std::string& region) {
      throw InputError(who + ": the " + region + " lies entirely outside " + extent_text +
                       "; check the coordinates (map x, y in the DEM's CRS; x and y swapped?)");
    };
    std::optional<transport::Region> region;
    switch (s.shape) {
      case SourceShape::kDisc: {
        const Vec2 c = dem.to_local(s.centre);
        const double dx = std::max({rect[0] - c.x(), 0.0, c.x() - rect[2]});
        const double dy = std::max({rect[1] - c.y(), 0.0, c.y() - rect[3]});
        if (dx * dx + dy * dy > s.radius * s.radius)
          outside("disc at x = " + text::format_number(s.centre.x(), 12) +
                  ", y = " + text::format_number(s.centre.y(), 12) + " with radius " +
                  text::format_number(s.radius) + " m");
        region.emplace(transport::Disc{c, s.radius});
        break;
      }
      case SourceShape::kPolygon: {
        transport::Polygon polygon;
        for (const Vec2& p : s.polygon) polygon.vertices.push_back(dem.to_local(p));
        region.emplace(polygon);
        // Disjoint unless an edge meets the extent or the extent lies inside the polygon.
        bool meets = region->contains(0.5 * (lo + hi));
        for (std::size_t k = 0, l = polygon.vertices.size() - 1;
             !meets && k < polygon.vertices.size(); l = k++)
          meets = segment_meets_rect(polygon.vertices[l], polygon.vertices[k], rect);
        if (!meets)
          outside("polygon with vertices from " + map_point(s.polygon.front()) + " to " +
                  map_point(s.polygon.back()));
        break;
      }
      case SourceShape::kMask: {
        if (!read_mask)
          throw InputError(who +
                           ": internal: a mask source needs a mask reader (io::read_source_mask)");
        transport::MaskGrid mask;
        try {
          mask = read_mask(s.mask);
        } catch (const InputError& e) {
          throw InputError(who + ": " + e.what());
        }
        if (mask.inside_count() == 0)
          throw InputError(who + ": mask '" + s.mask.string() + "' has no cell > 0 inside " +
                           extent_text);
        region.emplace(std::move(mask));
        break;
      }
    }
    out.push_back(
        s.continuous
            ? transport::Source::continuous(s.name, std::move(*region), s.rate, s.start, s.end)
            : transport::Source::instantaneous(s.name, std::move(*region), s.c0, s.start));
  }
  return out;
}

std::string sources_to_toml(const std::vector<SourceSpec>& specs) {
  std::ostringstream out;
  for (const SourceSpec& s : specs) {
    out << "\n[[source]]  # from " << s.origin << '\n';
    out << "name = " << string_literal(s.name) << '\n';
    if (!s.pollutant.empty()) out << "pollutant = " << string_literal(s.pollutant) << '\n';
    switch (s.shape) {
      case SourceShape::kDisc:
        out << "x = " << number_literal(s.centre.x()) << "  # m, map\n";
        out << "y = " << number_literal(s.centre.y()) << "  # m, map\n";
        out << "radius = " << number_literal(s.radius) << "  # m\n";
        break;
      case SourceShape::kPolygon:
        out << "polygon = [";
        for (std::size_t k = 0; k < s.polygon.size(); ++k)
          out << (k ? ", " : "") << '[' << number_literal(s.polygon[k].x()) << ", "
              << number_literal(s.polygon[k].y()) << ']';
        out << "]  # m, map\n";
        break;
      case SourceShape::kMask:
        out << "mask = " << string_literal(fs::absolute(s.mask).lexically_normal().string())
            << '\n';
        break;
    }
    if (s.continuous) {
      out << "rate = " << number_literal(s.rate) << "  # kg/s\n";
      out << "start = " << number_literal(s.start) << "  # s\n";
      out << "end = " << number_literal(s.end) << "  # s"
          << (std::isinf(s.end) ? ", until the run ends" : "") << '\n';
    } else {
      out << "c0 = " << number_literal(s.c0) << "  # kg/m^3\n";
      out << "start = " << number_literal(s.start) << "  # s, release time\n";
    }
    if (s.spill_volume > 0.0) out << "spill_volume_m3 = " << number_literal(s.spill_volume) << "  # m3\n";
    if (s.spill_rate > 0.0) {
      out << "spill_rate_m3_s = " << number_literal(s.spill_rate) << "  # m3/s\n";
      out << "spill_duration_s = " << number_literal(s.spill_duration) << "  # s\n";
    }
  }
  return out.str();
}

}  // namespace sphflood::scene
