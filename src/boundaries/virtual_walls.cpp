// Virtual boundary particles from polylines, their bucket lookup, and MVBP ghost generation.
#include "sphflood/boundaries/virtual_walls.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "sphflood/core/error.hpp"

namespace sphflood::boundaries {

void GhostBuffer::clear() {
  x.clear();
  y.clear();
  u.clear();
  v.clear();
  mass.clear();
  wall.clear();
}

void GhostBuffer::push_back(const Ghost& g, std::uint32_t virtual_index) {
  x.push_back(g.x.x());
  y.push_back(g.x.y());
  u.push_back(g.v.x());
  v.push_back(g.v.y());
  mass.push_back(g.mass);
  wall.push_back(virtual_index);
}

void GhostBuffer::reserve(std::size_t n) {
  x.reserve(n);
  y.reserve(n);
  u.reserve(n);
  v.reserve(n);
  mass.reserve(n);
  wall.reserve(n);
}

void GhostBuffer::resize(std::size_t n) {
  x.resize(n);
  y.resize(n);
  u.resize(n);
  v.resize(n);
  mass.resize(n);
  wall.resize(n);
}

void GhostBuffer::copy_to(GhostBuffer& to, std::size_t at) const {
  const auto a = static_cast<std::ptrdiff_t>(at);
  std::copy(x.begin(), x.end(), to.x.begin() + a);
  std::copy(y.begin(), y.end(), to.y.begin() + a);
  std::copy(u.begin(), u.end(), to.u.begin() + a);
  std::copy(v.begin(), v.end(), to.v.begin() + a);
  std::copy(mass.begin(), mass.end(), to.mass.begin() + a);
  std::copy(wall.begin(), wall.end(), to.wall.begin() + a);
}

std::array<Ghost, 2> mvbp_ghost_pair(const VirtualParticle& vp, const FluidPoint& i,
                                     WallSlip slip) {
  const Vec2& n = vp.n;
  Vec2 r = i.x - vp.x;
  double r_len = r.norm();
  const double r_min = kMinOffset * vp.dx;
  if (r_len < r_min) {
    // Stretching keeps the ghosts a finite distance from i, so W_ik and its gradient stay
    // bounded for a particle sitting on the wall.
    r = r_len > 0.0 ? Vec2(r * (r_min / r_len)) : Vec2(n * r_min);
    r_len = r_min;
  }
  const double lambda = vp.dx * i.h / i.h0;
  const double r_n = r.dot(n);
  const Vec2 r_t = r - r_n * n;
  const Vec2 offset = r_t + std::min(r_n, lambda) * n;

  const double v_n = i.v.dot(n);
  const Vec2 v_t = slip == WallSlip::kNoSlip ? Vec2(-(i.v - v_n * n)) : Vec2(i.v - v_n * n);
  const double mass = kGhostMassFactor * (vp.dx / i.h) * i.m0;
  // Distances are measured from x_v + r (i itself unless r was stretched) so that inside the cap
  // the normal velocity factors are exactly -1 and -3, whatever the stretch.
  const Vec2 x_i = vp.x + r;

  std::array<Ghost, 2> ghosts;
  const double factors[2] = {kGhostFactor1, kGhostFactor2};
  for (int k = 0; k < 2; ++k) {
    Ghost& g = ghosts[static_cast<std::size_t>(k)];
    g.x = vp.x - factors[k] * offset;
    g.v = v_t + v_n * (1.0 - (x_i - g.x).norm() / r_len) * n;
    g.mass = mass;
  }
  return ghosts;
}

namespace {

// Left or right unit perpendicular of the unit tangent t.
Vec2 normal_of(const Vec2& t, FluidSide side) {
  return side == FluidSide::kLeft ? Vec2(-t.y(), t.x()) : Vec2(t.y(), -t.x());
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Checks the points, drops zero-length segments and a repeated closing point.
std::vector<Vec2> clean_points(const WallPolyline& line, std::size_t index, double tol) {
  const std::string name = "walls: polyline " + std::to_string(index);
  std::vector<Vec2> pts;
  pts.reserve(line.points.size());
  for (const Vec2& p : line.points) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
      throw InputError(name + " has a non-finite point");
    if (pts.empty() || (p - pts.back()).norm() > tol) pts.push_back(p);
  }
  if (line.closed && pts.size() > 1 && (pts.back() - pts.front()).norm() <= tol) pts.pop_back();
  const std::size_t needed = line.closed ? 3 : 2;
  if (pts.size() < needed)
    throw InputError(name + " has " + std::to_string(pts.size()) + " distinct point(s); a" +
                     (line.closed ? " closed" : "n open") + " wall needs at least " +
                     std::to_string(needed));
  return pts;
}

struct Segment {
  Vec2 a, t, n;
  double length = 0.0, dx = 0.0;
  int pieces = 1;
};

void generate_polyline(const WallPolyline& line, std::size_t index, double dx_v,
                       std::vector<VirtualParticle>& out) {
  const std::vector<Vec2> pts = clean_points(line, index, 1e-9 * dx_v);
  const std::size_t n_pts = pts.size();
  const std::size_t n_seg = line.closed ? n_pts : n_pts - 1;

  std::vector<Segment> seg(n_seg);
  for (std::size_t s = 0; s < n_seg; ++s) {
    const Vec2& a = pts[s];
    const Vec2& b = pts[(s + 1) % n_pts];
    Segment& g = seg[s];
    g.a = a;
    g.length = (b - a).norm();
    g.t = (b - a) / g.length;
    g.n = normal_of(g.t, line.side);
    g.pieces = std::max(1, static_cast<int>(std::lround(g.length / dx_v)));
    g.dx = g.length / g.pieces;
    // Division points strictly inside the segment; its end points are the vertices below.
    for (int k = 1; k < g.pieces; ++k)
      out.push_back({g.a + (k * g.dx) * g.t, g.n, g.dx, false});
  }

  const double side_sign = line.side == FluidSide::kLeft ? 1.0 : -1.0;
  for (std::size_t j = 0; j < n_pts; ++j) {
    const bool has_in = line.closed || j > 0;
    const bool has_out = line.closed || j + 1 < n_pts;
    if (!has_in || !has_out) {  // free end of an open polyline
      const Segment& g = has_out ? seg[j] : seg[j - 1];
      out.push_back({pts[j], g.n, g.dx, false});
      continue;
    }
    const Segment& in = seg[(j + n_seg - 1) % n_seg];
    const Segment& o = seg[j % n_seg];
    const Vec2 sum = in.n + o.n;
    if (sum.norm() < 0.1) {
      // The wall doubles back on itself: the two faces keep their own normals.
      out.push_back({pts[j], in.n, in.dx, false});
      out.push_back({pts[j], o.n, o.dx, false});
    } else {
      out.push_back({pts[j], sum.normalized(), 0.5 * (in.dx + o.dx), false});
    }
    // Angle on the fluid side < 180 deg: the fluid particles near the corner miss ghosts in the
    // wedge beyond it, which one extra particle per segment supplies [formulation §4.1].
    if (side_sign * cross(in.t, o.t) > 1e-9) {
      out.push_back({pts[j] + in.dx * in.t, in.n, in.dx, true});
      out.push_back({pts[j] - o.dx * o.t, o.n, o.dx, true});
    }
  }
}

}  // namespace

VirtualWalls::VirtualWalls(const std::vector<WallPolyline>& lines, double dx_v,
                           double bucket_size) {
  if (!(dx_v > 0.0) || !std::isfinite(dx_v))
    throw InputError("walls: virtual particle spacing dx_v must be > 0 m (got " +
                     std::to_string(dx_v) + ")");
  if (!(bucket_size >= 0.0) || !std::isfinite(bucket_size))
    throw InputError("walls: bucket size must be >= 0 m (got " + std::to_string(bucket_size) +
                     ")");
  bucket_ = bucket_size > 0.0 ? bucket_size : 4.0 * dx_v;

  for (std::size_t l = 0; l < lines.size(); ++l) generate_polyline(lines[l], l, dx_v, particles_);
  if (particles_.size() >= std::numeric_limits<std::uint32_t>::max())
    throw InputError("walls: " + std::to_string(particles_.size()) +
                     " virtual particles exceed the 32-bit index; use a larger dx_v");
  build_buckets();

  // Merge rule [formulation §4.1]: the lowest index of a close group survives. The test uses
  // the original normals, so the result does not depend on the order the group is visited in.
  const std::size_t count = particles_.size();
  std::vector<Vec2> original(count);
  for (std::size_t v = 0; v < count; ++v) original[v] = particles_[v].n;
  std::vector<std::uint8_t> alive(count, 1);
  bool merged_any = false;
  for (std::size_t v = 0; v < count; ++v) {
    if (!alive[v]) continue;
    Vec2 n_sum = original[v];
    double dx_sum = particles_[v].dx;
    int group = 1;
    bool all_extensions = particles_[v].corner_extension;
    for_each_within(particles_[v].x, kMergeDistance * particles_[v].dx, [&](std::size_t w) {
      if (w <= v || !alive[w]) return;
      const double limit = kMergeDistance * std::min(particles_[v].dx, particles_[w].dx);
      if ((particles_[w].x - particles_[v].x).norm() >= limit) return;
      if ((original[v] + original[w]).norm() < 0.1) return;  // opposite faces of one wall
      alive[w] = 0;
      n_sum += original[w];
      dx_sum += particles_[w].dx;
      all_extensions = all_extensions && particles_[w].corner_extension;
      ++group;
    });
    if (group > 1) {
      merged_any = true;
      if (n_sum.norm() > 1e-12) particles_[v].n = n_sum.normalized();
      particles_[v].dx = dx_sum / group;
      // Two extensions of neighbouring corners can meet (DEM cells touching diagonally at both
      // ends of one face); merged with a wall particle the result lies on the wall.
      particles_[v].corner_extension = all_extensions;
    }
  }
  if (merged_any) {
    std::size_t kept = 0;
    for (std::size_t v = 0; v < count; ++v)
      if (alive[v]) particles_[kept++] = particles_[v];
    particles_.resize(kept);
    build_buckets();
  }
}

void VirtualWalls::build_buckets() {
  keys_.clear();
  start_.clear();
  row_.clear();
  if (particles_.empty()) return;
  lower_ = upper_ = particles_.front().x;
  for (const VirtualParticle& p : particles_) {
    lower_ = lower_.cwiseMin(p.x);
    upper_ = upper_.cwiseMax(p.x);
  }
  // Keys are cy * nx + cx in 64 bits and there is one row index entry per bucket row; a tiny
  // bucket over a huge extent is enlarged until both stay bounded (only the cost of a query
  // depends on the bucket size, never its result).
  const Vec2 extent = upper_ - lower_;
  const double max_rows = 16.0 * static_cast<double>(particles_.size()) + 1024.0;
  while ((extent.x() / bucket_ + 1.0) * (extent.y() / bucket_ + 1.0) > 1e18 ||
         extent.y() / bucket_ + 1.0 > max_rows)
    bucket_ *= 2.0;
  buckets_x_ = static_cast<std::int64_t>(extent.x() / bucket_) + 1;
  buckets_y_ = static_cast<std::int64_t>(extent.y() / bucket_) + 1;

  const auto key_of = [&](const Vec2& x) {
    const auto cx = std::min(static_cast<std::int64_t>((x.x() - lower_.x()) / bucket_),
                             buckets_x_ - 1);
    const auto cy = std::min(static_cast<std::int64_t>((x.y() - lower_.y()) / bucket_),
                             buckets_y_ - 1);
    return cy * buckets_x_ + cx;
  };
  std::vector<std::pair<std::int64_t, std::uint32_t>> order(particles_.size());
  for (std::size_t v = 0; v < particles_.size(); ++v)
    order[v] = {key_of(particles_[v].x), static_cast<std::uint32_t>(v)};
  // Sorting by (key, original index) groups each bucket contiguously and keeps the generation
  // order within it, so the result is deterministic.
  std::sort(order.begin(), order.end());
  std::vector<VirtualParticle> sorted(particles_.size());
  for (std::size_t s = 0; s < order.size(); ++s) {
    sorted[s] = particles_[order[s].second];
    if (keys_.empty() || keys_.back() != order[s].first) {
      keys_.push_back(order[s].first);
      start_.push_back(static_cast<std::uint32_t>(s));
    }
  }
  start_.push_back(static_cast<std::uint32_t>(order.size()));
  particles_ = std::move(sorted);
  row_.assign(static_cast<std::size_t>(buckets_y_) + 1, 0);
  for (const std::int64_t key : keys_) ++row_[static_cast<std::size_t>(key / buckets_x_) + 1];
  for (std::size_t cy = 0; cy < static_cast<std::size_t>(buckets_y_); ++cy) row_[cy + 1] += row_[cy];
}

void VirtualWalls::find_within(const Vec2& p, double radius, std::vector<std::size_t>& out) const {
  for_each_within(p, radius, [&](std::size_t v) { out.push_back(v); });
}

std::size_t VirtualWalls::append_ghosts(const FluidPoint& i, WallSlip slip,
                                        GhostBuffer& out) const {
  const std::size_t before = out.size();
  append_ghosts_probing(i, slip, 2.0 * i.h, out);
  return out.size() - before;
}

double VirtualWalls::append_ghosts_probing(const FluidPoint& i, WallSlip slip, double probe,
                                           GhostBuffer& out) const {
  const double reach = 2.0 * i.h;  // kernel support, formulation §1.1
  const double reach2 = reach * reach;
  double clearance2 = probe * probe;
  // The buckets of the probe include those of the reach and are walked in the same order, so
  // the ghosts are exactly those of a walk out to the reach.
  for_each_within(i.x, std::max(probe, reach), [&](std::size_t v) {
    const VirtualParticle& vp = particles_[v];
    const double d2 = (vp.x - i.x).squaredNorm();
    clearance2 = std::min(clearance2, d2);
    if (d2 >= reach2 || (i.x - vp.x).dot(vp.n) < 0.0) return;
    const std::array<Ghost, 2> pair = mvbp_ghost_pair(vp, i, slip);
    for (const Ghost& g : pair)
      if ((i.x - g.x).squaredNorm() < reach2) out.push_back(g, static_cast<std::uint32_t>(v));
  });
  return clearance2;
}

}  // namespace sphflood::boundaries
