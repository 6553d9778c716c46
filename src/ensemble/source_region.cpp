// The polygon a source position is drawn from: ear-clipping triangulation and the
// area-uniform, measure-preserving map of the unit square onto it.
#include <algorithm>
#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/ensemble/sampling.hpp"

namespace sphflood::ensemble {

namespace {

double cross(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b.x() - a.x()) * (c.y() - a.y()) - (b.y() - a.y()) * (c.x() - a.x());
}

// p strictly or on the edge inside the counter-clockwise triangle abc.
bool inside(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c) {
  return cross(a, b, p) >= 0.0 && cross(b, c, p) >= 0.0 && cross(c, a, p) >= 0.0;
}

double area(const std::array<Vec2, 3>& t) { return 0.5 * cross(t[0], t[1], t[2]); }

}  // namespace

std::vector<std::array<Vec2, 3>> triangulate(const std::vector<Vec2>& polygon) {
  if (polygon.size() < 3) throw InputError("ensemble.source_polygon needs at least 3 vertices");
  std::vector<Vec2> v = polygon;
  double twice_area = 0.0;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec2& a = v[k];
    const Vec2& b = v[(k + 1) % v.size()];
    twice_area += a.x() * b.y() - b.x() * a.y();
  }
  if (!(std::abs(twice_area) > 0.0)) throw InputError("ensemble.source_polygon has no area, or crosses itself; give the vertices in order around it");
  if (twice_area < 0.0) std::reverse(v.begin(), v.end());  // counter-clockwise from here on
  std::vector<std::array<Vec2, 3>> triangles;
  while (v.size() > 3) {
    bool clipped = false;
    for (std::size_t k = 0; k < v.size() && !clipped; ++k) {
      const std::size_t ip = (k + v.size() - 1) % v.size(), in = (k + 1) % v.size();
      const Vec2 &a = v[ip], &b = v[k], &c = v[in];
      if (!(cross(a, b, c) > 0.0)) continue;  // reflex or straight: no ear
      bool empty = true;
      for (std::size_t j = 0; j < v.size() && empty; ++j)
        if (j != ip && j != k && j != in && inside(v[j], a, b, c)) empty = false;
      if (!empty) continue;
      triangles.push_back({a, b, c});
      v.erase(v.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    // A simple polygon always has an ear (Meisters 1975); none means the outline crosses itself.
    if (!clipped) throw InputError("ensemble.source_polygon crosses itself; give the vertices in order around it");
  }
  triangles.push_back({v[0], v[1], v[2]});
  double total = 0.0;
  for (const auto& t : triangles) total += area(t);
  if (std::abs(total - 0.5 * std::abs(twice_area)) > 1e-9 * std::abs(twice_area))
    throw InputError("ensemble.source_polygon crosses itself; give the vertices in order around it");
  return triangles;
}

Vec2 polygon_point(const std::vector<std::array<Vec2, 3>>& triangles, double u1, double u2) {
  double total = 0.0;
  for (const auto& t : triangles) total += area(t);
  // The triangle whose slice of [0, 1) holds u1, and u1's place within that slice.
  double start = 0.0;
  std::size_t k = 0;
  for (; k + 1 < triangles.size(); ++k) {
    const double share = area(triangles[k]) / total;
    if (u1 < start + share) break;
    start += share;
  }
  const double share = area(triangles[k]) / total;
  const double v = std::clamp((u1 - start) / share, 0.0, 1.0);
  const auto& [a, b, c] = triangles[k];
  const double s = std::sqrt(v);
  return (1.0 - s) * a + s * (1.0 - u2) * b + s * u2 * c;
}

}  // namespace sphflood::ensemble
