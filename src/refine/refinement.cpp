// Particle splitting and merging: the square and §6 hexagon daughter patterns (and the choice
// between them by the water's speed), coalescing of
// nearest pairs, selection.
#include "sphflood/refine/refinement.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::refine {

double equivalent_h(const particles::FluidParticles& f, std::size_t i, double kappa) {
  return kappa * std::sqrt(f.mass[i] / f.rho[i]);
}

SplitCriterion split_criterion_from_name(const std::string& name) {
  if (name == "none") return SplitCriterion::kNone;
  if (name == "relative") return SplitCriterion::kRelative;
  if (name == "absolute") return SplitCriterion::kAbsolute;
  if (name == "spreading") return SplitCriterion::kSpreading;
  throw InputError("refine.criterion: unknown criterion \"" + name + "\" (use spreading, relative, absolute or none)");
}

SplitPattern split_pattern_from_name(const std::string& name) {
  if (name == "square4") return SplitPattern::kSquare4;
  if (name == "hexagon7") return SplitPattern::kHexagon7;
  if (name == "auto") return SplitPattern::kAuto;
  throw InputError("refine.pattern: unknown pattern \"" + name + "\" (use auto, square4 or hexagon7)");
}

std::string to_string(SplitPattern pattern) {
  switch (pattern) {
    case SplitPattern::kSquare4: return "square4";
    case SplitPattern::kHexagon7: return "hexagon7";
    case SplitPattern::kAuto: return "auto";
  }
  return "auto";
}

bool is_still(const particles::FluidParticles& f, std::size_t i) {
  return std::hypot(f.u_full[i], f.v_full[i]) <= kStillSpeed;
}

std::string to_string(SplitCriterion criterion) {
  switch (criterion) {
    case SplitCriterion::kNone: return "none";
    case SplitCriterion::kRelative: return "relative";
    case SplitCriterion::kAbsolute: return "absolute";
    case SplitCriterion::kSpreading: return "spreading";
  }
  return "none";
}

void RefinementSettings::validate() const {
  const auto bad = [](const std::string& key, double value, const std::string& accepted) {
    std::ostringstream m;
    m << "refine." << key << " = " << value << " is out of range: " << accepted;
    throw InputError(m.str());
  };
  const bool relative = criterion == SplitCriterion::kRelative || criterion == SplitCriterion::kSpreading;
  if (relative && !(factor > 0.0 && std::isfinite(factor)))
    bad("factor", factor, "give a positive multiple of the initial smoothing length (e.g. 1.5)");
  if (criterion == SplitCriterion::kAbsolute && !(h_max > 0.0 && std::isfinite(h_max)))
    bad("h_max_m", h_max, "give a positive smoothing length in metres");
  for (std::size_t k = 0; k < zones.size(); ++k)
    if (!(zones[k].h_target > 0.0 && std::isfinite(zones[k].h_target)))
      bad("zones (zone " + std::to_string(k + 1) + ", H)", zones[k].h_target, "give a positive smoothing length in metres");
  if (criterion == SplitCriterion::kNone && zones.empty() && enabled)
    throw InputError("refine: splitting is enabled but nothing asks for it: set refine.criterion to spreading, "
                     "relative or absolute, or give at least one box in refine.zones");
  if (criterion == SplitCriterion::kSpreading && !(shallowness > 0.0 && std::isfinite(shallowness)))
    bad("shallowness", shallowness, "give the largest depth over h_eq that splits, > 0 (e.g. 0.1)");
  if (!(depth_min >= 0.0 && std::isfinite(depth_min))) bad("depth_min_m", depth_min, "give a depth >= 0 m");
  if (!(epsilon > 0.0 && epsilon < 1.0)) bad("epsilon", epsilon, "the hexagon radius over h must lie in (0, 1); §6 uses 0.4");
  if (!(alpha > 0.0 && alpha <= 2.0)) bad("alpha", alpha, "the daughters' h over the parent's must lie in (0, 2]; §6 uses 0.9");
  if (!(merge_factor > 0.0 && merge_factor <= 0.5))
    bad("merge_factor", merge_factor, "must lie in (0, 0.5] so that merging never undoes a split");
  if (max_particles == 0) bad("max_particles", 0.0, "give a positive particle count");
}

namespace {

// The direction of the pattern's first axis: along the flow, x at rest (§6.1).
double pattern_angle(const particles::FluidParticles& f, std::size_t i) {
  const double uf = f.u_full[i], vf = f.v_full[i];
  return std::abs(uf) > 1e-3 || std::abs(vf) > 1e-3 ? std::atan2(vf, uf) : 0.0;
}

// Appends `count` copies of row i to every array; returns the first new row.
std::size_t append_copies(particles::FluidParticles& f, std::size_t i, int count) {
  const std::size_t first = f.size();
  f.resize(first + static_cast<std::size_t>(count));
  for (auto& [name, a] : f.named_arrays()) {
    const double value = (*a)[i];
    std::fill(a->begin() + static_cast<std::ptrdiff_t>(first), a->end(), value);
  }
  return first;
}

// A daughter's smoothing length and its own references at birth (rho = the parent's).
void set_daughter_size(particles::FluidParticles& f, std::size_t d, double h, double rho) {
  f.h[d] = f.h0[d] = h;
  f.rho[d] = f.rho0[d] = rho;
}

}  // namespace

std::size_t split_square(particles::FluidParticles& f, std::size_t i, double kappa) {
  const double m = f.mass[i], h = f.h[i], rho = f.rho[i];
  const double x0 = f.x[i], y0 = f.y[i], theta = pattern_angle(f, i);
  const double c = std::cos(theta), s = std::sin(theta), a = 0.25 * h / kappa;
  const std::size_t first = append_copies(f, i, kSquareDaughters - 1);
  const double corners[kSquareDaughters][2] = {{-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
  for (int k = 0; k < kSquareDaughters; ++k) {
    const std::size_t d = k == 0 ? i : first + static_cast<std::size_t>(k - 1);
    const double px = a * corners[k][0], py = a * corners[k][1];
    f.x[d] = x0 + c * px - s * py;
    f.y[d] = y0 + s * px + c * py;
    f.mass[d] = 0.25 * m;
    set_daughter_size(f, d, 0.5 * h, rho);
  }
  return first;
}

double hexagon_size(const particles::FluidParticles& f, std::size_t i, double kappa) {
  return std::min(f.h[i], equivalent_h(f, i, kappa));
}

std::size_t split_hexagon(particles::FluidParticles& f, std::size_t i, double epsilon, double alpha, double kappa) {
  const double m = f.mass[i], h = hexagon_size(f, i, kappa), rho = f.rho[i];
  const double x0 = f.x[i], y0 = f.y[i], theta = pattern_angle(f, i);
  const std::size_t first = append_copies(f, i, kDaughters - 1);
  const double m_vertex = kVertexMassFraction * m;
  const double radius = epsilon * h;
  for (int k = 0; k < kDaughters - 1; ++k) {
    const std::size_t d = first + static_cast<std::size_t>(k);
    const double angle = theta + k * kPi / 3.0;
    f.x[d] = x0 + radius * std::cos(angle);
    f.y[d] = y0 + radius * std::sin(angle);
    f.mass[d] = m_vertex;
  }
  f.mass[i] = m - 6.0 * m_vertex;
  for (std::size_t d : {i, first, first + 1, first + 2, first + 3, first + 4, first + 5}) set_daughter_size(f, d, alpha * h, rho);
  return first;
}

void merge_particles(particles::FluidParticles& f, std::size_t a, std::size_t b) {
  using K = kernels::CubicSpline<2>;
  const double ma = f.mass[a], mb = f.mass[b], m = ma + mb;
  const double area = ma / f.rho[a] + mb / f.rho[b];
  const double xm = (ma * f.x[a] + mb * f.x[b]) / m, ym = (ma * f.y[a] + mb * f.y[b]) / m;
  const double ra = std::hypot(xm - f.x[a], ym - f.y[a]), rb = std::hypot(xm - f.x[b], ym - f.y[b]);
  const double S = ma * K::value(ra, f.h[a]) + mb * K::value(rb, f.h[b]);
  // m W(0, h) = S with W(0, h) = W(0, 1) / h^2. (§6.2 prints the constant as 7 pi / 10; the
  // kernel's own self value is 10 / (7 pi) / h^2, which is what makes the two sides equal.)
  const double h = std::sqrt(m * K::value(0.0, 1.0) / S);
  // Mass-weighted means of every field; the fields fixed below are then overwritten.
  for (auto& [name, arr] : f.named_arrays()) {
    auto& v = *arr;
    v[a] = (ma * v[a] + mb * v[b]) / m;
  }
  f.x[a] = xm;
  f.y[a] = ym;
  f.mass[a] = m;
  f.h[a] = f.h0[a] = h;
  f.rho[a] = f.rho0[a] = m / area;
  f.depth[a] = f.rho[a] / kWaterDensity;
}

Refiner::Refiner(RefinementSettings settings, int dim, double h_ref) : s_(std::move(settings)), h_ref_(h_ref) {
  s_.validate();
  if (dim != 2)
    throw InputError("refine: particle splitting and merging are implemented for 2-D runs only (formulation §6); "
                     "switch refine off for this 1-D run");
  if (!(h_ref > 0.0 && std::isfinite(h_ref))) throw InputError("refine: the initial particles give no reference size");
}

namespace {

// The global criterion's threshold on h_eq (infinity for none).
double global_threshold(const RefinementSettings& s, double h_ref) {
  switch (s.criterion) {
    case SplitCriterion::kRelative:
    case SplitCriterion::kSpreading: return s.factor * h_ref;
    case SplitCriterion::kAbsolute: return s.h_max;
    case SplitCriterion::kNone: break;
  }
  return std::numeric_limits<double>::infinity();
}

// The smallest h_target of the zones containing p, or t where none asks for less.
double zone_threshold(const RefinementSettings& s, Vec2 p, double t) {
  for (const auto& z : s.zones)
    if (z.h_target < t && z.region.contains(p)) t = z.h_target;
  return t;
}

}  // namespace

double Refiner::split_threshold(Vec2 p) const { return zone_threshold(s_, p, global_threshold(s_, h_ref_)); }

bool Refiner::wants_split(const particles::FluidParticles& f, std::size_t i) const {
  if (!(f.depth[i] > s_.depth_min)) return false;
  const double h_eq = equivalent_h(f, i, s_.kappa);
  const Vec2 p(f.x[i], f.y[i]);
  // The spreading criterion leaves deep water to the zones.
  const bool global_applies = s_.criterion != SplitCriterion::kSpreading || f.depth[i] < s_.shallowness * h_eq;
  const double global = global_applies ? global_threshold(s_, h_ref_) : std::numeric_limits<double>::infinity();
  return h_eq > zone_threshold(s_, p, global);
}

bool Refiner::uses_hexagon(const particles::FluidParticles& f, std::size_t i) const {
  return s_.pattern == SplitPattern::kHexagon7 || (s_.pattern == SplitPattern::kAuto && !is_still(f, i));
}

double Refiner::pattern_size(const particles::FluidParticles& f, std::size_t i, bool hexagon) const {
  return hexagon ? hexagon_size(f, i, s_.kappa) : f.h[i];
}

double Refiner::daughter_distance(double h, bool hexagon) const {
  return hexagon ? s_.epsilon * h : std::sqrt(2.0) * 0.25 * h / s_.kappa;
}

double Refiner::placement_reach(double h, bool hexagon) const {
  return hexagon ? s_.epsilon * h : 1.5 * 0.25 * h / s_.kappa;
}

double Refiner::merge_limit(Vec2 p) const {
  const double t = split_threshold(p);
  return std::isfinite(t) ? s_.merge_factor * t : h_ref_;
}

// Pairs of mutual nearest neighbours among the particles small enough to merge.
std::size_t Refiner::merge_step(particles::FluidParticles& f) {
  const std::size_t n = f.size();
  candidates_.clear();
  cx_.clear(), cy_.clear(), ch_.clear();
  for (std::size_t i = 0; i < n; ++i)
    if (equivalent_h(f, i, s_.kappa) < merge_limit(Vec2(f.x[i], f.y[i]))) {
      candidates_.push_back(i);
      cx_.push_back(f.x[i]);
      cy_.push_back(f.y[i]);
      ch_.push_back(f.h[i]);
    }
  const std::size_t nc = candidates_.size();
  if (nc < 2) return 0;
  grid_.build(cx_, cy_, ch_, 2);
  list_.build(grid_, neighbors::NeighborCriterion::kSymmetric);
  // Nearest candidate within min(h_a, h_b); ties go to the lower index (lists are sorted).
  std::vector<std::size_t> nearest(nc, nc);
  for (std::size_t c = 0; c < nc; ++c) {
    double best = std::numeric_limits<double>::infinity();
    for (const auto o : list_.neighbors(c)) {
      const double r = std::hypot(cx_[c] - cx_[o], cy_[c] - cy_[o]);
      if (r < std::min(ch_[c], ch_[o]) && r < best) best = r, nearest[c] = o;
    }
  }
  keep_.assign(n, 1);
  std::size_t merges = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::size_t o = nearest[c];
    if (o == nc || o < c || nearest[o] != c) continue;
    const std::size_t a = candidates_[c], b = candidates_[o];
    const double m = f.mass[a] + f.mass[b];
    const Vec2 xm((f.mass[a] * f.x[a] + f.mass[b] * f.x[b]) / m, (f.mass[a] * f.y[a] + f.mass[b] * f.y[b]) / m);
    const double h_eq = s_.kappa * std::sqrt(f.mass[a] / f.rho[a] + f.mass[b] / f.rho[b]);
    if (!(h_eq <= merge_limit(xm))) continue;
    merge_particles(f, a, b);
    keep_[b] = 0;
    changed_[a] = 1;
    ++merges;
  }
  if (merges > 0) compact_all(f);
  return merges;
}

// Removes the rows with keep_ == 0 from the particles and from changed_.
void Refiner::compact_all(particles::FluidParticles& f) {
  std::size_t k = 0;
  for (std::size_t i = 0; i < keep_.size(); ++i)
    if (keep_[i]) changed_[k++] = changed_[i];
  changed_.resize(k);
  f.compact(keep_);
}

RefinementCounts Refiner::apply(particles::FluidParticles& f, const PlacementCheck& can_place, const WallGap& wall_gap) {
  RefinementCounts counts;
  changed_.assign(f.size(), 0);
  if (s_.merge) counts.merges = static_cast<long>(merge_step(f));
  const std::size_t n = f.size();  // daughters appended below are not candidates again
  split_rows_.clear();
  for (std::size_t i = 0; i < n; ++i) {
    if (!wants_split(f, i)) continue;
    const bool hexagon = uses_hexagon(f, i);
    if (!can_place(f.x[i], f.y[i], placement_reach(pattern_size(f, i, hexagon), hexagon))) continue;
    split_rows_.push_back(i);
  }
  if (split_rows_.empty()) return counts;

  // The particles near the candidates in cells of the largest pattern reach (daughter distance
  // plus joining distance): the 3 x 3 cells round a daughter hold every particle it could join.
  // Daughters are added as they are placed.
  double cell = 0.0;
  for (const std::size_t i : split_rows_)
    cell = std::max(cell, (1.0 + kCoincidence) * daughter_distance(pattern_size(f, i, uses_hexagon(f, i)), uses_hexagon(f, i)));
  const auto key = [cell](double x, double y, int di = 0, int dj = 0) {
    const auto cx = static_cast<std::int64_t>(std::floor(x / cell)) + di;
    const auto cy = static_cast<std::int64_t>(std::floor(y / cell)) + dj;
    return (cx << 32) ^ (cy & 0xffffffffLL);
  };
  for (auto& [k, rows] : cells_) rows.clear();
  for (const std::size_t i : split_rows_)
    for (int di = -1; di <= 1; ++di)
      for (int dj = -1; dj <= 1; ++dj) cells_[key(f.x[i], f.y[i], di, dj)];
  for (std::size_t j = 0; j < n; ++j) {
    const auto it = cells_.find(key(f.x[j], f.y[j]));
    if (it != cells_.end()) it->second.push_back(j);
  }
  keep_.assign(n, 1);
  for (const std::size_t i : split_rows_) {
    const bool hexagon = uses_hexagon(f, i);
    const int new_rows = hexagon ? kDaughters : kSquareDaughters;
    if (f.size() + new_rows - 1 > s_.max_particles) {
      ++counts.refused;
      if (!warned_) {
        warned_ = true;
        log::warning("refine: splitting stopped at " + std::to_string(f.size()) + " particles (refine.max_particles = " +
                     std::to_string(s_.max_particles) + "); the flood is resolved more coarsely from here on");
      }
      continue;
    }
    const double radius = daughter_distance(pattern_size(f, i, hexagon), hexagon), join = kCoincidence * radius;
    const std::size_t first = hexagon ? split_hexagon(f, i, s_.epsilon, s_.alpha, s_.kappa) : split_square(f, i, s_.kappa);
    ++counts.splits;
    keep_.resize(f.size(), 1);
    changed_.resize(f.size(), 1);
    changed_[i] = 1;
    // The square's first daughter (row i) is off the parent's position: it too may land on a
    // particle, but it is the row the others would join, so it is only recorded in the cells.
    if (!hexagon) cells_[key(f.x[i], f.y[i])].push_back(i);
    for (std::size_t d = first; d < f.size(); ++d) {
      std::size_t onto = d;
      if (hexagon && wall_gap && 2.0 * wall_gap(f.x[d], f.y[d]) < radius) {
        onto = i;
      } else {
        double nearest = join;
        for (int di = -1; di <= 1; ++di)
          for (int dj = -1; dj <= 1; ++dj) {
            const auto it = cells_.find(key(f.x[d], f.y[d], di, dj));
            if (it == cells_.end()) continue;
            for (const std::size_t j : it->second) {
              const double r = std::hypot(f.x[j] - f.x[d], f.y[j] - f.y[d]);
              if (keep_[j] && j != i && r < nearest) nearest = r, onto = j;
            }
          }
      }
      if (onto == d) {
        cells_[key(f.x[d], f.y[d])].push_back(d);
        continue;
      }
      merge_particles(f, onto, d);
      keep_[d] = 0;
      changed_[onto] = 1;
      ++counts.joined;
    }
  }
  if (counts.joined > 0) compact_all(f);
  return counts;
}

}  // namespace sphflood::refine
