// Polyline walls as modified virtual boundary particles (MVBP) and the ghosts they make on the fly.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphflood/boundaries/mirror_walls.hpp"
#include "sphflood/core/types.hpp"

namespace sphflood::boundaries {

// Which side of a polyline the fluid is on, looking along the direction of travel.
enum class FluidSide { kLeft, kRight };

// One wall polyline in local coordinates (m). The fluid is on `side` of the direction of travel
// (kLeft by default), so a closed polyline listed counter-clockwise holds the fluid inside it and
// one listed clockwise keeps the fluid outside (an island). A closed polyline lists each vertex
// once; a repeated first point at the end is accepted and dropped.
struct WallPolyline {
  std::vector<Vec2> points;
  bool closed = false;
  FluidSide side = FluidSide::kLeft;
};

// A virtual particle: position x_v (m), unit normal n_v pointing into the fluid, spacing dx_v (m).
struct VirtualParticle {
  Vec2 x{0.0, 0.0};
  Vec2 n{0.0, 1.0};
  double dx = 0.0;
  bool corner_extension = false;  // the extra particle beyond a corner, outside the fluid side
};

// The fluid particle i that ghosts are made for (formulation §4.1).
struct FluidPoint {
  Vec2 x{0.0, 0.0};  // x_i, m
  Vec2 v{0.0, 0.0};  // v_i, m s^-1
  double h = 0.0;    // h_i, m
  double h0 = 0.0;   // h_i^0, initial smoothing length, m
  double m0 = 0.0;   // m_i^0, initial mass, kg
};

// One ghost particle; depth, density, h and concentration are those of i and are not stored.
struct Ghost {
  Vec2 x{0.0, 0.0};
  Vec2 v{0.0, 0.0};
  double mass = 0.0;
};

// Ghosts of one or more fluid particles as structure-of-arrays. clear() keeps the capacity, so a
// buffer reused particle after particle stops allocating once it has held the largest ghost set.
struct GhostBuffer {
  std::vector<double> x, y;  // m
  std::vector<double> u, v;  // m s^-1
  std::vector<double> mass;  // kg
  std::vector<std::uint32_t> wall;  // index of the virtual particle that made the ghost

  std::size_t size() const { return x.size(); }
  void clear();
  void push_back(const Ghost& g, std::uint32_t virtual_index);
  void reserve(std::size_t n);
  void resize(std::size_t n);
  // Copies every ghost into `to` from position `at` on (`to` already holds that many more).
  void copy_to(GhostBuffer& to, std::size_t at) const;
};

// Ghost constants of formulation §4.1 [CODE].
inline constexpr double kGhostFactor1 = 1.0;    // f_1
inline constexpr double kGhostFactor2 = 3.0;    // f_2
inline constexpr double kGhostMassFactor = 2.4; // m_k = 2.4 (dx_v / h_i) m_i^0; 2.4 = 2 kappa
inline constexpr double kMinOffset = 0.2;       // |r| >= 0.2 dx_v
inline constexpr double kMergeDistance = 0.5;   // merge closer than 0.5 min dx_v

// The two ghosts k = 1, 2 that virtual particle v makes for fluid particle i [formulation §4.1
// steps 1-4, normal-direction cap; Vacondio, Rogers & Stansby 2012]:
//   r = x_i - x_v, stretched to length 0.2 dx_v if shorter (along n_v if r = 0);
//   lambda = dx_v h_i / h_i^0;  r_n = r.n_v,  r_t = r - r_n n_v;
//   x_k = x_v - f_k [ r_t + min(r_n, lambda) n_v ],  f_1 = 1, f_2 = 3;
//   m_k = 2.4 (dx_v / h_i) m_i^0;
//   v_k = +-(v_i - v_i,n n_v) + v_i,n (1 - |x_i - x_k| / |r|) n_v, with v_i,n = v_i.n_v and the
//         tangential part kept (free slip) or reversed (no slip); here x_i means x_v + r, i.e.
//         i moved out to the stretched offset, so the factors below hold for a particle on the
//         wall too.
// Within the cap (r_n <= lambda) this is the point reflection x_1 = 2 x_v - x_i,
// x_2 = 4 x_v - 3 x_i with normal velocities -v_i,n and -3 v_i,n. The cap acts along n_v rather
// than per Cartesian component, so it is exact for oblique walls as well [ASSUMED improvement].
// Beyond the cap the normal velocity factor mixes in the tangential offset (|x_i - x_k| is the
// full distance, as the formulation states). Requires h_i > 0 and h_i^0 > 0. The ghosts enter
// the density sum, alpha_i, the momentum and continuity sums with h_i (formulation §4.1 step 5).
std::array<Ghost, 2> mvbp_ghost_pair(const VirtualParticle& vp, const FluidPoint& i,
                                     WallSlip slip);

// A set of virtual particles built from wall polylines, with a bucket grid for "all virtual
// particles within R of p" queries. Immutable after construction, so concurrent queries from
// several threads are safe.
class VirtualWalls {
 public:
  // Builds the virtual particles [formulation §4.1 "Generation"]:
  //  * each segment of length L is cut into N = max(1, round(L / dx_v)) equal pieces; its N + 1
  //    end and division points become virtual particles with spacing L / N and the segment's
  //    unit normal (the left or right perpendicular of its direction, per WallPolyline::side);
  //  * the end particles of two consecutive segments coincide at their shared vertex and are
  //    merged there at once (the merge rule below, applied along the polyline): one particle
  //    with the normalised mean of the two normals (the bisector) and the mean spacing, since
  //    each end particle stood for half a piece. Doing this per vertex rather than by distance
  //    keeps a point that the polyline visits twice (a wall touching itself) as two particles;
  //  * at a vertex whose angle on the fluid side is < 180 deg both segments are extended by one
  //    extra particle beyond the vertex (x = vertex + dx_v t_in with the incoming normal and
  //    vertex - dx_v t_out with the outgoing one; flagged corner_extension); the free ends of
  //    open polylines are not extended;
  //  * finally any two particles closer than 0.5 min(dx_v) are merged (overlapping polylines,
  //    an extension particle next to the next particle of a slightly bent polyline): the later
  //    one is deleted and the kept one gets the normalised mean normal and the mean spacing of
  //    the group it absorbed (and is a corner_extension only if all of them were). Particles
  //    with almost opposite normals (|n_a + n_b| < 0.1) are never merged: they are the two
  //    faces of a wall that touches itself (DEM cells meeting at a corner, a wall that doubles
  //    back) and each serves its own side.
  // `bucket_size` (m) is the side of the lookup buckets; 0 chooses 4 dx_v. Throws InputError
  // for dx_v <= 0, non-finite points, or a polyline with fewer than 2 (open) or 3 (closed)
  // distinct points. An empty polyline list gives an empty set.
  VirtualWalls(const std::vector<WallPolyline>& lines, double dx_v, double bucket_size = 0.0);

  std::size_t size() const { return particles_.size(); }
  bool empty() const { return particles_.empty(); }
  const VirtualParticle& operator[](std::size_t v) const { return particles_[v]; }
  const std::vector<VirtualParticle>& particles() const { return particles_; }
  double bucket_size() const { return bucket_; }

  // Calls f(v) for every virtual particle v with |x_v - p| < radius.
  template <class F>
  void for_each_within(const Vec2& p, double radius, F&& f) const;

  // Appends the indices of the virtual particles within `radius` of p to `out` (not cleared).
  void find_within(const Vec2& p, double radius, std::vector<std::size_t>& out) const;

  // Appends to `out` (not cleared) the ghosts of fluid particle i: mvbp_ghost_pair for every
  // virtual particle with |x_v - x_i| < 2 h_i, keeping only ghosts with |x_i - x_k| < 2 h_i.
  // Reach 2 h_i is enough: for r.n_v >= 0 every ghost has |x_i - x_k| >= |r|, so a virtual
  // particle farther than the kernel support cannot make a ghost inside it, and a ghost outside
  // the support adds nothing to any SPH sum (W = 0). Virtual particles with r.n_v < 0 (i lies
  // behind that face: the far face of a corner or of a wall touching itself) are skipped
  // [ASSUMED]: reflecting through them would put ghosts inside the fluid. Returns the number of
  // ghosts appended. Allocation-free once `out` has enough capacity.
  std::size_t append_ghosts(const FluidPoint& i, WallSlip slip, GhostBuffer& out) const;

  // append_ghosts, with the walk over the buckets taken out to `probe` (m) instead of 2 h_i:
  // returns the squared distance from x_i to the nearest virtual particle closer than
  // max(probe, 2 h_i), or probe^2 where there is none. Every query of for_each_within at x_i
  // out to a radius whose square is at most that finds nothing (its buckets and tests are a
  // subset of this walk's), so a later call at the same x_i with (2 h_i)^2 at most that
  // appends no ghost and may be skipped.
  double append_ghosts_probing(const FluidPoint& i, WallSlip slip, double probe,
                               GhostBuffer& out) const;

 private:
  void build_buckets();

  std::vector<VirtualParticle> particles_;  // sorted by bucket key
  double bucket_ = 0.0;
  Vec2 lower_{0.0, 0.0};  // lower corner of bucket (0, 0)
  Vec2 upper_{0.0, 0.0};  // upper corner of the particles' bounding box
  std::int64_t buckets_x_ = 1;  // bucket columns, for the key cy * buckets_x_ + cx
  std::int64_t buckets_y_ = 1;  // bucket rows
  // Only occupied buckets are stored (walls are lines, a dense 2-D grid would be mostly empty):
  // keys_[b] is the key of the b-th occupied bucket in ascending order, its particles are
  // particles_[start_[b] .. start_[b + 1]), and the occupied buckets of bucket row cy are
  // keys_[row_[cy] .. row_[cy + 1]).
  std::vector<std::int64_t> keys_;
  std::vector<std::uint32_t> start_;
  std::vector<std::uint32_t> row_;
};

template <class F>
void VirtualWalls::for_each_within(const Vec2& p, double radius, F&& f) const {
  if (particles_.empty() || !(radius > 0.0)) return;
  if (p.x() + radius < lower_.x() || p.x() - radius > upper_.x() ||
      p.y() + radius < lower_.y() || p.y() - radius > upper_.y())
    return;
  // Clamping in floating point first keeps the conversion defined for huge radii and NaN.
  const auto clamp_cell = [](double t, std::int64_t n) {
    if (!(t > 0.0)) return std::int64_t{0};
    if (t >= static_cast<double>(n - 1)) return n - 1;
    return static_cast<std::int64_t>(t);
  };
  const std::int64_t cx0 = clamp_cell((p.x() - radius - lower_.x()) / bucket_, buckets_x_);
  const std::int64_t cx1 = clamp_cell((p.x() + radius - lower_.x()) / bucket_, buckets_x_);
  const std::int64_t cy0 = clamp_cell((p.y() - radius - lower_.y()) / bucket_, buckets_y_);
  const std::int64_t cy1 = clamp_cell((p.y() + radius - lower_.y()) / bucket_, buckets_y_);
  const double r2 = radius * radius;
  for (std::int64_t cy = cy0; cy <= cy1; ++cy) {
    // A binary search among the few occupied buckets of the row, then walk them in order.
    const std::int64_t first = cy * buckets_x_ + cx0, last = cy * buckets_x_ + cx1;
    const std::size_t row_end = row_[static_cast<std::size_t>(cy) + 1];
    std::size_t lo = row_[static_cast<std::size_t>(cy)], hi = row_end;
    while (lo < hi) {
      const std::size_t mid = (lo + hi) / 2;
      if (keys_[mid] < first)
        lo = mid + 1;
      else
        hi = mid;
    }
    for (std::size_t b = lo; b < row_end && keys_[b] <= last; ++b)
      for (std::uint32_t v = start_[b]; v < start_[b + 1]; ++v)
        if ((particles_[v].x - p).squaredNorm() < r2) f(static_cast<std::size_t>(v));
  }
}

}  // namespace sphflood::boundaries
