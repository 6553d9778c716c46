// Splitting and merging after the drift, the daughters' placement rules, and their counts.
#include "sphflood/integrate/refinement_operator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sphflood/core/types.hpp"

namespace sphflood::integrate {

namespace {

const std::string kPrefix = "simulation/refinement/";

void save_counts(StateRecord& r, const std::string& prefix, const refine::RefinementCounts& c) {
  r.integers[prefix + "splits"] = {c.splits};
  r.integers[prefix + "merges"] = {c.merges};
  r.integers[prefix + "refused"] = {c.refused};
  r.integers[prefix + "joined"] = {c.joined};
}

refine::RefinementCounts restore_counts(const StateRecord& r, const std::string& prefix) {
  return {r.integer(prefix + "splits"), r.integer(prefix + "merges"), r.integer(prefix + "refused"),
          r.integer(prefix + "joined")};
}

}  // namespace

RefinementOperator::RefinementOperator(refine::RefinementSettings settings, int dim, PlacementLimits limits)
    : settings_(std::move(settings)), dim_(dim), limits_(limits) {}

void RefinementOperator::start(double area) {
  if (enabled()) refiner_.emplace(settings_, dim_, settings_.kappa * std::sqrt(area));
}

bool RefinementOperator::apply(particles::FluidParticles& f) {
  if (!refiner_) return false;
  const std::size_t before = f.size();
  const refine::RefinementCounts c =
      refiner_->apply(f, [this](double x, double y, double r) { return can_place_daughters(x, y, r); },
                      [this](double x, double y) { return mirror_wall_gap(x, y); });
  total_ += c;
  pending_ += c;
  if (c.splits > 0) boundaries::wrap(limits_.periodic, f, f.size(), dim_);
  return f.size() != before || c.merges > 0;
}

// Distance from (x, y) to the nearest side of the wall box, whose mirror ghosts image the
// particles (sides not set are NaN and skipped).
double RefinementOperator::mirror_wall_gap(double x, double y) const {
  const auto& w = limits_.walls;
  double gap = std::numeric_limits<double>::infinity();
  for (const double d : {x - w.x_min, w.x_max - x, y - w.y_min, w.y_max - y})
    if (d == d) gap = std::min(gap, d);
  return gap;
}

// Daughters within r of (x, y) must land inside the walls and the domain box
// (across a periodic side they are wrapped), clear of virtual walls and of open-boundary
// buffers: a daughter behind a wall would be reflected or removed, and one in a buffer strip
// would leave the fluid at once.
bool RefinementOperator::can_place_daughters(double x, double y, double r) const {
  const auto& w = limits_.walls;
  const auto& c = limits_.domain;
  if (x - r < w.x_min || x + r > w.x_max || y - r < w.y_min || y + r > w.y_max) return false;  // NaN: no wall
  if (x - r < c.x_lo || x + r > c.x_hi || y - r < c.y_lo || y + r > c.y_hi) return false;
  if (limits_.virtual_walls) {
    bool near = false;
    // A wall within 2 r (its virtual particles sit half a spacing inside their face).
    limits_.virtual_walls->for_each_within(Vec2(x, y), 2.0 * r, [&](std::size_t) { near = true; });
    if (near) return false;
  }
  if (limits_.buffer_zones)
    for (const auto& z : *limits_.buffer_zones) {
      const auto& b = z.particles();
      const double reach = r + z.width();
      for (std::size_t k = 0; k < b.x.size(); ++k)
        if (std::hypot(b.x[k] - x, b.y[k] - y) < reach) return false;
    }
  return true;
}

void RefinementOperator::save(StateRecord& r) const {
  if (!refiner_) return;
  r.scalars[kPrefix + "reference_h"] = refiner_->reference_h();
  save_counts(r, kPrefix + "total/", total_);
  save_counts(r, kPrefix + "pending/", pending_);
}

void RefinementOperator::restore(const StateRecord& r) {
  if (!enabled()) return;
  refiner_.emplace(settings_, dim_, r.scalar(kPrefix + "reference_h"));
  total_ = restore_counts(r, kPrefix + "total/");
  pending_ = restore_counts(r, kPrefix + "pending/");
}

}  // namespace sphflood::integrate
