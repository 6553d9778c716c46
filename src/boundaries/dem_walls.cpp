// Boundary tracing of the DEM validity mask into closed, merged, oriented wall polylines.
#include "sphflood/boundaries/dem_walls.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>

#include "sphflood/core/error.hpp"

namespace sphflood::boundaries {

namespace {

// Directions on the grid of cell corners (nodes), counter-clockwise in index space
// (X = column, Y = row): a left turn is +1 modulo 4.
constexpr int kStepX[4] = {1, 0, -1, 0};
constexpr int kStepY[4] = {0, 1, 0, -1};

// A unit face between a valid cell and a nodata cell (or the edge), directed so that the valid
// cell is on its left in index space.
struct Face {
  std::int64_t from = 0;  // node id Y * (width + 1) + X
  int dir = 0;
  bool operator<(const Face& o) const { return from != o.from ? from < o.from : dir < o.dir; }
};

}  // namespace

double signed_area(const std::vector<Vec2>& polygon) {
  double twice = 0.0;
  for (std::size_t k = 0; k < polygon.size(); ++k) {
    const Vec2& a = polygon[k];
    const Vec2& b = polygon[(k + 1) % polygon.size()];
    twice += a.x() * b.y() - a.y() * b.x();
  }
  return 0.5 * twice;
}

std::vector<WallPolyline> dem_wall_polylines(const terrain::Dem& dem) {
  const int width = dem.width(), height = dem.height();
  const std::string name = "DEM '" + dem.source + "'";
  if (width < 0 || height < 0)
    throw InputError(name + ": negative grid size " + std::to_string(width) + " x " +
                     std::to_string(height));
  const std::size_t cells = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  if (dem.valid.size() != cells)
    throw InputError(name + ": validity mask has " + std::to_string(dem.valid.size()) +
                     " entries, the grid " + std::to_string(width) + " x " +
                     std::to_string(height) + " needs " + std::to_string(cells));

  // Raster axes in local coordinates: one pixel step along a row and along a column.
  const Vec2 centre00 = dem.geo.cell_centre_local(0, 0);
  const Vec2 step_col = dem.geo.cell_centre_local(1, 0) - centre00;
  const Vec2 step_row = dem.geo.cell_centre_local(0, 1) - centre00;
  const double det = step_col.x() * step_row.y() - step_col.y() * step_row.x();
  if (!(std::abs(det) > 0.0))
    throw InputError(name + ": degenerate geotransform (pixel area 0), cannot trace its walls");

  const auto valid = [&](int col, int row) {
    return col >= 0 && row >= 0 && col < width && row < height &&
           dem.valid[dem.index(col, row)] != 0;
  };
  const std::int64_t nodes_x = std::int64_t{width} + 1;
  const auto node = [&](int x, int y) { return std::int64_t{y} * nodes_x + x; };

  std::vector<Face> faces;
  for (int row = 0; row < height; ++row)
    for (int col = 0; col < width; ++col) {
      if (!valid(col, row)) continue;
      // Counter-clockwise round the cell [col, col+1] x [row, row+1] of index space.
      if (!valid(col, row - 1)) faces.push_back({node(col, row), 0});
      if (!valid(col + 1, row)) faces.push_back({node(col + 1, row), 1});
      if (!valid(col, row + 1)) faces.push_back({node(col + 1, row + 1), 2});
      if (!valid(col - 1, row)) faces.push_back({node(col, row + 1), 3});
    }
  std::sort(faces.begin(), faces.end());
  std::vector<std::uint8_t> used(faces.size(), 0);

  // Local position of node (X, Y): the lowest-index corner of cell (X, Y), half a pixel step
  // back along both raster axes from its centre (the formula holds past the last cell too).
  const auto node_local = [&](std::int64_t id) {
    const int x = static_cast<int>(id % nodes_x), y = static_cast<int>(id / nodes_x);
    return Vec2(dem.geo.cell_centre_local(x, y) - 0.5 * (step_col + step_row));
  };
  // Index space is mapped to local coordinates with a reflection for north-up rasters
  // (rows run south): the loops are reversed there to keep the valid cells on the left.
  const bool mirrored = det < 0.0;

  std::vector<std::pair<double, WallPolyline>> traced;  // (signed area, polyline)
  std::vector<std::int64_t> loop_nodes;
  std::vector<int> loop_dirs;
  for (std::size_t start = 0; start < faces.size(); ++start) {
    if (used[start]) continue;
    loop_nodes.clear();
    loop_dirs.clear();
    std::size_t f = start;
    do {
      used[f] = 1;
      loop_nodes.push_back(faces[f].from);
      loop_dirs.push_back(faces[f].dir);
      const int dir = faces[f].dir;
      const std::int64_t next = faces[f].from + kStepX[dir] + kStepY[dir] * nodes_x;
      // Every node has as many faces leaving as arriving: one, or two where valid cells touch
      // only at that corner. There the left turn keeps to the same valid cell (4-connectivity).
      const auto range =
          std::equal_range(faces.begin(), faces.end(), Face{next, 0},
                           [](const Face& a, const Face& b) { return a.from < b.from; });
      const auto count = range.second - range.first;
      std::size_t chosen = static_cast<std::size_t>(range.first - faces.begin());
      if (count == 2 && range.first->dir != (dir + 1) % 4) ++chosen;
      f = chosen;
    } while (f != start);

    // Keep only the nodes where the direction changes; start at one so none is split.
    const std::size_t n = loop_dirs.size();
    std::size_t first = 0;
    while (first < n && loop_dirs[first] == loop_dirs[(first + n - 1) % n]) ++first;
    WallPolyline line;
    line.closed = true;
    line.side = FluidSide::kLeft;
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t a = (first + k) % n;
      if (loop_dirs[a] != loop_dirs[(a + n - 1) % n])
        line.points.push_back(node_local(loop_nodes[a]));
    }
    if (mirrored) std::reverse(line.points.begin(), line.points.end());
    const double area = signed_area(line.points);
    traced.emplace_back(area, std::move(line));
  }

  std::stable_sort(traced.begin(), traced.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<WallPolyline> lines;
  lines.reserve(traced.size());
  for (auto& t : traced) lines.push_back(std::move(t.second));
  return lines;
}

namespace {

// Parameter interval [t0, t1] of a -> b inside the gate rectangle (Liang-Barsky in the gate's
// frame); false when the segment misses it.
bool clip_to_gate(const Vec2& a, const Vec2& b, const OpenBoundary& g, double ahead, double behind, double& t0,
                  double& t1) {
  const Vec2 la = g.local(a), lb = g.local(b), d = lb - la;
  const double lo[2] = {-behind, 0.0}, hi[2] = {ahead, g.length()};
  t0 = 0.0;
  t1 = 1.0;
  for (int axis = 0; axis < 2; ++axis) {
    const double p = d[axis], q0 = la[axis] - lo[axis], q1 = hi[axis] - la[axis];
    if (p == 0.0) {
      if (q0 < 0.0 || q1 < 0.0) return false;
      continue;
    }
    double ta = -q0 / p, tb = q1 / p;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 >= t1) return false;
  }
  return true;
}

}  // namespace

std::vector<WallPolyline> open_gates(const std::vector<WallPolyline>& walls, const std::vector<OpenBoundary>& gates,
                                     double ahead, double behind) {
  if (gates.empty()) return walls;
  std::vector<WallPolyline> out;
  for (const WallPolyline& w : walls) {
    const std::size_t n = w.points.size();
    const std::size_t segments = w.closed ? n : (n > 0 ? n - 1 : 0);
    // The kept pieces of every segment, in order along the polyline.
    std::vector<std::pair<Vec2, Vec2>> kept;
    bool cut = false;
    for (std::size_t k = 0; k < segments; ++k) {
      const Vec2 a = w.points[k], b = w.points[(k + 1) % n];
      std::vector<std::pair<double, double>> removed;
      for (const auto& g : gates) {
        double t0 = 0.0, t1 = 0.0;
        if (clip_to_gate(a, b, g, ahead, behind, t0, t1)) removed.emplace_back(t0, t1);
      }
      if (removed.empty()) {
        kept.emplace_back(a, b);
        continue;
      }
      cut = true;
      std::sort(removed.begin(), removed.end());
      double t = 0.0;
      for (const auto& [r0, r1] : removed) {
        if (r0 > t) kept.emplace_back(a + t * (b - a), a + r0 * (b - a));
        t = std::max(t, r1);
      }
      if (t < 1.0) kept.emplace_back(a + t * (b - a), b);
    }
    if (!cut) {
      out.push_back(w);
      continue;
    }
    // Join pieces that meet end to start into open polylines; for a closed wall the run that
    // ends at the first vertex continues into the one that starts there.
    std::vector<WallPolyline> runs;
    for (const auto& [a, b] : kept) {
      if ((b - a).norm() <= 0.0) continue;
      if (runs.empty() || runs.back().points.back() != a) {
        runs.push_back(WallPolyline{{a}, false, w.side});
      }
      runs.back().points.push_back(b);
    }
    if (w.closed && runs.size() > 1 && runs.back().points.back() == runs.front().points.front()) {
      auto& last = runs.back().points;
      last.insert(last.end(), runs.front().points.begin() + 1, runs.front().points.end());
      runs.front() = std::move(runs.back());
      runs.pop_back();
    }
    out.insert(out.end(), runs.begin(), runs.end());
  }
  return out;
}

}  // namespace sphflood::boundaries
