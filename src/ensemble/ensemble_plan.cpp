// The [ensemble] scene keys parsed into an EnsemblePlan, with errors naming the key and the fix.
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/ensemble/sampling.hpp"

namespace sphflood::ensemble {

namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t k = s.find(sep, start);
    parts.push_back(trim(s.substr(start, k == std::string::npos ? std::string::npos : k - start)));
    if (k == std::string::npos) return parts;
    start = k + 1;
  }
}

// A finite number, or InputError naming `what`.
double number(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v))
    throw InputError(what + ": '" + text + "' is not a number");
  return v;
}

std::vector<double> number_list(const std::string& text, const std::string& key) {
  std::vector<double> out;
  if (trim(text).empty()) return out;
  for (const auto& part : split(text, ',')) {
    const double v = number(part, key);
    if (!(v > 0.0)) throw InputError(key + ": threshold " + part + " must be above 0");
    out.push_back(v);
  }
  return out;
}

// One "KEY=DIST(a,b,...)" entry of ensemble.vary.
VariedKey parse_entry(const std::string& entry) {
  const std::string where = "ensemble.vary entry '" + entry + "'";
  const std::size_t eq = entry.find('=');
  if (eq == std::string::npos)
    throw InputError(where + ": write KEY=DIST(a,b), e.g. roughness=lognormal(0.035,0.3)");
  VariedKey v;
  v.key = trim(entry.substr(0, eq));
  const scene::KeySpec* spec = scene::find_key(v.key);
  if (!spec) {
    std::vector<std::string> names;
    for (const auto& k : scene::schema()) names.push_back(k.key);
    const std::string near = text::nearest(v.key, names);
    throw InputError(where + ": unknown scene key '" + v.key + "'" +
                     (near.empty() ? "" : " (did you mean '" + near + "'?)") + "; `sphflood schema` lists them");
  }
  if (spec->type != scene::KeyType::kNumber && spec->type != scene::KeyType::kInteger &&
      spec->type != scene::KeyType::kNumberOrPath)
    throw InputError(where + ": '" + v.key + "' is not a numeric key; only numbers and integers can vary");
  if (v.key.rfind("ensemble.", 0) == 0) throw InputError(where + ": the ensemble's own keys cannot vary");
  v.integer = spec->type == scene::KeyType::kInteger;
  const std::string rhs = trim(entry.substr(eq + 1));
  const std::size_t open = rhs.find('(');
  if (open == std::string::npos || rhs.back() != ')')
    throw InputError(where + ": write DIST(a,b) with DIST uniform, normal, lognormal or choice");
  const std::string dist = trim(rhs.substr(0, open));
  for (const auto& p : split(rhs.substr(open + 1, rhs.size() - open - 2), ','))
    v.params.push_back(number(p, where));
  const auto need = [&](std::size_t n, const char* form) {
    if (v.params.size() != n) throw InputError(where + ": " + dist + " takes " + form);
  };
  if (dist == "uniform") {
    v.distribution = Distribution::kUniform;
    need(2, "(lo,hi)");
    if (!(v.params[0] < v.params[1])) throw InputError(where + ": uniform(lo,hi) needs lo < hi");
  } else if (dist == "normal") {
    v.distribution = Distribution::kNormal;
    need(2, "(mean,sd)");
    if (!(v.params[1] > 0.0)) throw InputError(where + ": normal(mean,sd) needs sd > 0");
  } else if (dist == "lognormal") {
    v.distribution = Distribution::kLognormal;
    need(2, "(median,sigma) with ln X ~ N(ln median, sigma^2)");
    if (!(v.params[0] > 0.0) || !(v.params[1] > 0.0))
      throw InputError(where + ": lognormal(median,sigma) needs median > 0 and sigma > 0");
  } else if (dist == "choice") {
    v.distribution = Distribution::kChoice;
    if (v.params.empty()) throw InputError(where + ": choice(v1,v2,...) needs at least one value");
  } else {
    throw InputError(where + ": unknown distribution '" + dist + "'; use uniform, normal, lognormal or choice");
  }
  return v;
}

}  // namespace

EnsemblePlan parse_plan(const scene::Scene& sc) {
  EnsemblePlan plan;
  plan.members = sc.integer("ensemble.members");
  plan.seed = static_cast<std::uint64_t>(sc.integer("ensemble.seed"));
  plan.sampling = sc.string("ensemble.sampling") == "monte_carlo" ? Sampling::kMonteCarlo : Sampling::kLatinHypercube;
  const std::string vary = sc.string("ensemble.vary");
  if (!trim(vary).empty())
    for (const auto& entry : split(vary, ';')) {
      if (entry.empty()) continue;  // a trailing ';'
      VariedKey v = parse_entry(entry);
      for (const auto& other : plan.varied)
        if (other.key == v.key) throw InputError("ensemble.vary: '" + v.key + "' is varied twice; keep one entry");
      plan.varied.push_back(std::move(v));
    }
  const std::string disc = sc.string("ensemble.source_disc");
  if (!trim(disc).empty()) {
    const auto parts = split(disc, ',');
    if (parts.size() != 3) throw InputError("ensemble.source_disc '" + disc + "': write \"X,Y,R\" in DEM map units");
    plan.source_disc = true;
    plan.disc_centre = {number(parts[0], "ensemble.source_disc X"), number(parts[1], "ensemble.source_disc Y")};
    plan.disc_radius = number(parts[2], "ensemble.source_disc R");
    if (!(plan.disc_radius > 0.0)) throw InputError("ensemble.source_disc: the radius R must be above 0");
  }
  const std::string polygon = sc.string("ensemble.source_polygon");
  if (!trim(polygon).empty()) {
    if (plan.source_disc)
      throw InputError("ensemble.source_disc and ensemble.source_polygon are both set; keep one region to draw from");
    for (const auto& vertex : split(polygon, ';')) {
      if (vertex.empty()) continue;
      const auto xy = split(vertex, ',');
      if (xy.size() != 2)
        throw InputError("ensemble.source_polygon vertex '" + vertex + "': write \"X1,Y1; X2,Y2; X3,Y3; ...\"");
      plan.source_polygon.emplace_back(number(xy[0], "ensemble.source_polygon X"),
                                       number(xy[1], "ensemble.source_polygon Y"));
    }
    (void)triangulate(plan.source_polygon);  // refuses a degenerate or self-crossing outline now
  }
  plan.depth_thresholds = number_list(sc.string("ensemble.depth_thresholds_m"), "ensemble.depth_thresholds_m");
  plan.concentration_thresholds =
      number_list(sc.string("ensemble.concentration_thresholds"), "ensemble.concentration_thresholds");
  plan.member_snapshots = sc.boolean("ensemble.member_snapshots");
  return plan;
}

}  // namespace sphflood::ensemble
