// Pollutant sources: region containment, instantaneous and continuous injection, mass ledger.
#include "sphflood/transport/sources.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"

namespace sphflood::transport {
namespace {

std::string point_text(const Vec2& p) {
  return "(" + text::format_number(p.x(), 12) + ", " + text::format_number(p.y(), 12) + ")";
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Even-odd crossing test (PNPOLY) with points on an edge counted as inside. `tolerance` (m) is
// the distance from an edge within which a point is on it; it only decides boundary points.
bool polygon_contains(const std::vector<Vec2>& v, const Vec2& p, double tolerance) {
  const std::size_t n = v.size();
  bool inside = false;
  for (std::size_t k = 0, l = n - 1; k < n; l = k++) {
    const Vec2& a = v[l];
    const Vec2& b = v[k];
    const Vec2 ab = b - a;
    const Vec2 ap = p - a;
    const double len2 = ab.squaredNorm();
    // On the segment: close to its line and between its ends.
    if (std::abs(cross(ab, ap)) <= tolerance * std::sqrt(len2)) {
      const double t = ap.dot(ab);
      if (t >= -tolerance * std::sqrt(len2) && t <= len2 + tolerance * std::sqrt(len2)) return true;
    }
    if ((a.y() > p.y()) != (b.y() > p.y())) {
      const double x_cross = a.x() + ab.x() * (p.y() - a.y()) / ab.y();
      if (p.x() < x_cross) inside = !inside;
    }
  }
  return inside;
}

double polygon_area(const std::vector<Vec2>& v) {
  double twice = 0.0;
  for (std::size_t k = 0, l = v.size() - 1; k < v.size(); l = k++) twice += cross(v[l], v[k]);
  return 0.5 * twice;
}

}  // namespace

bool MaskGrid::contains(Vec2 p) const {
  const double fi = std::floor((p.x() - origin.x()) / dx);
  const double fj = std::floor((p.y() - origin.y()) / dy);
  if (!(fi >= 0.0 && fi < nx && fj >= 0.0 && fj < ny)) return false;  // also rejects NaN
  const auto i = static_cast<std::size_t>(fi);
  const auto j = static_cast<std::size_t>(fj);
  return inside[j * static_cast<std::size_t>(nx) + i] != 0;
}

std::size_t MaskGrid::inside_count() const {
  return static_cast<std::size_t>(
      std::count_if(inside.begin(), inside.end(), [](std::uint8_t f) { return f != 0; }));
}

Region::Region(Disc disc) : shape_(disc) {
  if (!(disc.radius > 0.0) || !std::isfinite(disc.radius) || !disc.centre.allFinite())
    throw InputError("a source disc needs a finite centre and a radius > 0 m (got radius " +
                     text::format_number(disc.radius) + " m)");
  bounds_ = {disc.centre.x() - disc.radius, disc.centre.y() - disc.radius,
             disc.centre.x() + disc.radius, disc.centre.y() + disc.radius};
}

Region::Region(Polygon polygon) {
  const auto& v = polygon.vertices;
  if (v.size() < 3)
    throw InputError("a source polygon needs at least 3 vertices (got " + std::to_string(v.size()) +
                     ")");
  bounds_ = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
             -std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const Vec2& p : v) {
    if (!p.allFinite()) throw InputError("a source polygon has a vertex that is not finite");
    bounds_ = {std::min(bounds_[0], p.x()), std::min(bounds_[1], p.y()),
               std::max(bounds_[2], p.x()), std::max(bounds_[3], p.y())};
  }
  if (polygon_area(v) == 0.0)
    throw InputError("a source polygon has zero area (its vertices are collinear)");
  shape_ = std::move(polygon);
}

Region::Region(MaskGrid mask) {
  if (mask.nx <= 0 || mask.ny <= 0 || !(mask.dx > 0.0) || !(mask.dy > 0.0) ||
      mask.inside.size() != static_cast<std::size_t>(mask.nx) * static_cast<std::size_t>(mask.ny) ||
      !mask.origin.allFinite())
    throw InputError("a source mask needs nx, ny > 0, cell sizes > 0 and nx * ny flags");
  bounds_ = {mask.origin.x(), mask.origin.y(), mask.origin.x() + mask.nx * mask.dx,
             mask.origin.y() + mask.ny * mask.dy};
  shape_ = std::move(mask);
}

bool Region::contains(Vec2 p, int dim) const {
  if (p.x() < bounds_[0] || p.x() > bounds_[2]) return false;
  if (const auto* disc = std::get_if<Disc>(&shape_)) {
    if (dim == 1) return std::abs(p.x() - disc->centre.x()) <= disc->radius;
    return (p - disc->centre).squaredNorm() <= disc->radius * disc->radius;
  }
  if (p.y() < bounds_[1] || p.y() > bounds_[3]) return false;
  if (const auto* polygon = std::get_if<Polygon>(&shape_)) {
    const double scale = std::max({1.0, bounds_[2] - bounds_[0], bounds_[3] - bounds_[1]});
    return polygon_contains(polygon->vertices, p, 1e-12 * scale);
  }
  return std::get<MaskGrid>(shape_).contains(p);
}

std::array<double, 4> Region::bounds() const { return bounds_; }

std::string Region::describe() const {
  if (const auto* disc = std::get_if<Disc>(&shape_))
    return "disc centre " + point_text(disc->centre) + " radius " +
           text::format_number(disc->radius) + " m (local)";
  if (const auto* polygon = std::get_if<Polygon>(&shape_))
    return "polygon of " + std::to_string(polygon->vertices.size()) + " vertices from " +
           point_text(Vec2(bounds_[0], bounds_[1])) + " to " +
           point_text(Vec2(bounds_[2], bounds_[3])) + " (local)";
  const auto& mask = std::get<MaskGrid>(shape_);
  return "mask of " + std::to_string(mask.inside_count()) + " cells from " +
         point_text(Vec2(bounds_[0], bounds_[1])) + " to " +
         point_text(Vec2(bounds_[2], bounds_[3])) + " (local)";
}

Source Source::instantaneous(std::string name, Region region, double c0, double t0) {
  if (!(c0 >= 0.0) || !std::isfinite(c0))
    throw InputError("source '" + name + "': c0 = " + text::format_number(c0) +
                     " kg/m^3 must be a finite number >= 0");
  if (!(t0 >= 0.0) || !std::isfinite(t0))
    throw InputError("source '" + name + "': release time " + text::format_number(t0) +
                     " s must be finite and >= 0");
  Source s{std::move(name), std::move(region)};
  s.kind = SourceKind::kInstantaneous;
  s.c0 = c0;
  s.t0 = s.t1 = t0;
  return s;
}

Source Source::continuous(std::string name, Region region, double rate, double t0, double t1) {
  if (!(rate >= 0.0) || !std::isfinite(rate))
    throw InputError("source '" + name + "': rate = " + text::format_number(rate) +
                     " kg/s must be a finite number >= 0");
  if (!(t0 >= 0.0) || !std::isfinite(t0))
    throw InputError("source '" + name + "': start " + text::format_number(t0) +
                     " s must be finite and >= 0");
  if (!(t1 >= t0))
    throw InputError("source '" + name + "': end " + text::format_number(t1) +
                     " s is before start " + text::format_number(t0) + " s");
  Source s{std::move(name), std::move(region)};
  s.kind = SourceKind::kContinuous;
  s.rate = rate;
  s.t0 = t0;
  s.t1 = t1;
  return s;
}

SourceSet::SourceSet(std::vector<Source> sources) {
  for (auto& s : sources) add(std::move(s));
}

void SourceSet::add(Source source) {
  SourceRecord record;
  record.name = source.name;
  ledger_.per_source.push_back(std::move(record));
  sources_.push_back(std::move(source));
  warned_dry_.push_back(0);
}

double SourceSet::collect_inside(const particles::FluidParticles& f, std::size_t n_fluid, int dim,
                                 std::size_t k) {
  const Region& region = sources_[k].region;
  inside_.clear();
  double mass = 0.0;
  for (std::size_t i = 0; i < n_fluid; ++i) {
    if (!(f.mass[i] > 0.0) || !region.contains(Vec2(f.x[i], f.y[i]), dim)) continue;
    inside_.push_back(i);
    mass += f.mass[i];
  }
  return mass;
}

double SourceSet::add_concentration(particles::FluidParticles& f, std::size_t s, double dc) const {
  std::vector<double>& conc = f.concentration(s);
  double added = 0.0;
  for (const std::size_t i : inside_) {
    const double before = conc[i];
    conc[i] = before + dc;
    // What the array now holds, not dc: the ledger matches sum m C / rho_w to round-off.
    added += f.mass[i] / kWaterDensity * (conc[i] - before);
  }
  return added;
}

void SourceSet::warn_dry(std::size_t k, double t) {
  if (warned_dry_[k]) return;
  warned_dry_[k] = 1;
  const Source& s = sources_[k];
  log::warning(
      "source '" + s.name + "': no fluid particle inside its region (" + s.region.describe() +
      ") at t = " + text::format_number(t) + " s; " +
      (s.kind == SourceKind::kInstantaneous
           ? std::string("the release of c0 = ") + text::format_number(s.c0) + " kg/m^3 is lost"
           : std::string("its mass is not injected while it stays dry")) +
      " (recorded in the source ledger)");
}

void SourceSet::release(particles::FluidParticles& f, std::size_t n_fluid, int dim, std::size_t k,
                        double t, SourceStep& step) {
  SourceRecord& record = ledger_.per_source[k];
  record.released = true;
  if (collect_inside(f, n_fluid, dim, k) == 0.0) {
    record.dry_release = true;
    warn_dry(k, t);
    return;
  }
  const double added = add_concentration(f, sources_[k].species, sources_[k].c0);
  record.injected_kg += added;
  ledger_.injected_kg += added;
  step.injected_kg += added;
}

SourceStep SourceSet::apply_initial(particles::FluidParticles& f, std::size_t n_fluid, int dim,
                                    double t_start) {
  SourceStep step;
  for (std::size_t k = 0; k < sources_.size(); ++k) {
    const Source& s = sources_[k];
    if (s.kind == SourceKind::kInstantaneous && !ledger_.per_source[k].released && s.t0 <= t_start)
      release(f, n_fluid, dim, k, t_start, step);
  }
  return step;
}

SourceStep SourceSet::apply(particles::FluidParticles& f, std::size_t n_fluid, int dim,
                            double t_begin, double t_end) {
  SourceStep step;
  for (std::size_t k = 0; k < sources_.size(); ++k) {
    const Source& s = sources_[k];
    SourceRecord& record = ledger_.per_source[k];
    if (s.kind == SourceKind::kInstantaneous) {
      if (record.released || s.t0 > t_end) continue;
      if (s.t0 <= t_begin)
        log::warning("source '" + s.name + "': release at t0 = " + text::format_number(s.t0) +
                     " s applied late, at t = " + text::format_number(t_end) +
                     " s (apply_initial was not called before the first step)");
      release(f, n_fluid, dim, k, t_end, step);
      continue;
    }
    const double overlap = std::min(t_end, s.t1) - std::max(t_begin, s.t0);
    if (!(overlap > 0.0) || s.rate == 0.0) continue;
    const double dm = s.rate * overlap;
    const double mass_inside = collect_inside(f, n_fluid, dim, k);
    if (mass_inside == 0.0) {
      record.not_injected_kg += dm;
      record.dry_time_s += overlap;
      ledger_.not_injected_kg += dm;
      step.not_injected_kg += dm;
      warn_dry(k, t_end);
      continue;
    }
    // Equal dC for every particle inside: sum_i m_i / rho_w dC = dM.
    const double added = add_concentration(f, sources_[k].species, dm * kWaterDensity / mass_inside);
    record.injected_kg += added;
    ledger_.injected_kg += added;
    step.injected_kg += added;
  }
  return step;
}

void SourceSet::save(StateRecord& r, const std::string& prefix) const {
  r.integers[prefix + "count"] = {static_cast<std::int64_t>(sources_.size())};
  for (std::size_t k = 0; k < sources_.size(); ++k) {
    const auto& rec = ledger_.per_source[k];
    const std::string p = prefix + std::to_string(k) + "/";
    r.scalars[p + "injected_kg"] = rec.injected_kg;
    r.scalars[p + "not_injected_kg"] = rec.not_injected_kg;
    r.scalars[p + "dry_time_s"] = rec.dry_time_s;
    r.integers[p + "released"] = {rec.released ? 1 : 0};
    r.integers[p + "dry_release"] = {rec.dry_release ? 1 : 0};
    r.integers[p + "warned_dry"] = {warned_dry_[k]};
  }
  r.scalars[prefix + "injected_kg"] = ledger_.injected_kg;
  r.scalars[prefix + "not_injected_kg"] = ledger_.not_injected_kg;
}

void SourceSet::restore(const StateRecord& r, const std::string& prefix) {
  const auto count = r.integers.find(prefix + "count");
  if (count == r.integers.end() || count->second.size() != 1 ||
      count->second.front() != static_cast<std::int64_t>(sources_.size()))
    throw InputError("checkpoint: the pollutant sources differ from the run's (" +
                     std::to_string(sources_.size()) + " sources now); resume with the same sources");
  for (std::size_t k = 0; k < sources_.size(); ++k) {
    auto& rec = ledger_.per_source[k];
    const std::string p = prefix + std::to_string(k) + "/";
    rec.injected_kg = r.scalar(p + "injected_kg");
    rec.not_injected_kg = r.scalar(p + "not_injected_kg");
    rec.dry_time_s = r.scalar(p + "dry_time_s");
    rec.released = r.integer(p + "released") != 0;
    rec.dry_release = r.integer(p + "dry_release") != 0;
    warned_dry_[k] = static_cast<std::uint8_t>(r.integer(p + "warned_dry"));
  }
  ledger_.injected_kg = r.scalar(prefix + "injected_kg");
  ledger_.not_injected_kg = r.scalar(prefix + "not_injected_kg");
}

}  // namespace sphflood::transport
