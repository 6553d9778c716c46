// Level fill from a seed cell with an explicit stack, dam segment test, depth-grid statistics.
#include "sphflood/setup/initial_water.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"

namespace sphflood::setup {
namespace {

using terrain::Dem;

std::string map_point(const Dem& dem, const Vec2& local) {
  const Vec2 m = dem.geo.to_map(local);
  return "x = " + text::format_number(m.x(), 12) + ", y = " + text::format_number(m.y(), 12);
}

std::string extent_text(const Dem& dem) {
  const auto e = dem.geo.extent();
  return "x " + text::format_number(e[0], 12) + " .. " + text::format_number(e[2], 12) + ", y " +
         text::format_number(e[1], 12) + " .. " + text::format_number(e[3], 12);
}

std::string dem_name(const Dem& dem) {
  return dem.source.empty() ? std::string("the DEM") : "DEM '" + dem.source + "'";
}

// Closed-extent test in map coordinates, with a tolerance of 1e-9 of the extent's size so a
// point typed exactly on the raster border (or recovered from it through the local origin) is
// inside.
bool inside_extent(const Dem& dem, const Vec2& local) {
  const auto e = dem.geo.extent();
  const Vec2 m = dem.geo.to_map(local);
  const double tol = 1e-9 * std::max(e[2] - e[0], e[3] - e[1]);
  return m.x() >= e[0] - tol && m.x() <= e[2] + tol && m.y() >= e[1] - tol && m.y() <= e[3] + tol;
}

// Cell (col, row) containing a local point inside the closed extent; points on the far
// border belong to the last column/row.
std::array<int, 2> cell_of(const Dem& dem, const Vec2& local) {
  const Vec2 p = dem.geo.pixel_of_local(local);
  const int col = std::clamp(static_cast<int>(std::floor(p.x())), 0, dem.width() - 1);
  const int row = std::clamp(static_cast<int>(std::floor(p.y())), 0, dem.height() - 1);
  return {col, row};
}

double cross(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

int sign_with(double v, double tol) { return v > tol ? 1 : (v < -tol ? -1 : 0); }

bool in_box(const Vec2& p, const Vec2& q, const Vec2& c, double tol) {
  return c.x() >= std::min(p.x(), q.x()) - tol && c.x() <= std::max(p.x(), q.x()) + tol &&
         c.y() >= std::min(p.y(), q.y()) - tol && c.y() <= std::max(p.y(), q.y()) + tol;
}

}  // namespace

std::size_t WaterGrid::wet_cells() const {
  return static_cast<std::size_t>(
      std::count_if(depth.begin(), depth.end(), [](double d) { return d > 0.0; }));
}

double WaterGrid::volume() const {
  double sum = 0.0;
  for (double d : depth) sum += d;
  return sum * cell_area;
}

double WaterGrid::max_depth() const {
  double m = 0.0;
  for (double d : depth) m = std::max(m, d);
  return m;
}

bool segments_touch(const Vec2& p, const Vec2& q, const Vec2& a, const Vec2& b) {
  // Orientation tests [CLRS §33.1] with every near-zero orientation taken as "on the line":
  // a distance tolerance of 1e-9 of the longer segment. Rounding can then only report a touch
  // that is not there (block a step), never miss one (leak through the dam).
  const double l_pq = (q - p).norm();
  const double l_ab = (b - a).norm();
  const double tol = 1e-9 * std::max(l_pq, l_ab);
  const int s1 = sign_with(cross(p, q, a), tol * l_pq);
  const int s2 = sign_with(cross(p, q, b), tol * l_pq);
  const int s3 = sign_with(cross(a, b, p), tol * l_ab);
  const int s4 = sign_with(cross(a, b, q), tol * l_ab);
  if (s1 * s2 < 0 && s3 * s4 < 0) return true;  // proper crossing
  if (s1 == 0 && in_box(p, q, a, tol)) return true;
  if (s2 == 0 && in_box(p, q, b, tol)) return true;
  if (s3 == 0 && in_box(a, b, p, tol)) return true;
  if (s4 == 0 && in_box(a, b, q, tol)) return true;
  return false;
}

WaterGrid fill_from_seed(const Dem& dem, double level, Vec2 seed_local,
                         std::optional<Segment> dam_local, FillReport* report) {
  if (!std::isfinite(level))
    throw InputError("water level must be a finite elevation in metres (got " +
                     text::format_number(level) + ")");
  if (dem.width() <= 0 || dem.height() <= 0 || dem.elevation.size() != dem.cell_count() ||
      dem.valid.size() != dem.elevation.size())
    throw InputError("level fill: " + dem_name(dem) + " has no cells");
  if (!inside_extent(dem, seed_local))
    throw InputError("water seed at " + map_point(dem, seed_local) + " is outside " +
                     dem_name(dem) + " (extent " + extent_text(dem) +
                     "); give the seed in the DEM's CRS (map units), inside the reservoir");
  const auto [seed_col, seed_row] = cell_of(dem, seed_local);
  const std::size_t seed_k = dem.index(seed_col, seed_row);
  const Vec2 seed_centre = dem.geo.cell_centre_local(seed_col, seed_row);
  const std::string seed_cell = "cell (col " + std::to_string(seed_col) + ", row " +
                                std::to_string(seed_row) + ", centre " +
                                map_point(dem, seed_centre) + ")";
  if (!dem.valid[seed_k])
    throw InputError("water seed at " + map_point(dem, seed_local) + " falls on the nodata " +
                     seed_cell + " of " + dem_name(dem) +
                     "; move the seed onto valid terrain inside the reservoir");
  const double seed_bed = dem.elevation[seed_k];
  if (!(seed_bed < level)) {
    const auto [lo, hi] = dem.elevation_range();
    throw InputError("water seed at " + map_point(dem, seed_local) + ": the bed of " + seed_cell +
                     " is at " + text::format_number(seed_bed) +
                     " m, at or above the water level " + text::format_number(level) +
                     " m, so nothing would be filled; raise the level above " +
                     text::format_number(seed_bed) +
                     " m or move the seed into the reservoir (valid bed of the DEM: " +
                     text::format_number(lo) + " .. " + text::format_number(hi) + " m)");
  }

  if (dam_local) {
    const Segment& dam = *dam_local;
    for (const Vec2* end : {&dam.a, &dam.b})
      if (!inside_extent(dem, *end))
        throw InputError("dam end at " + map_point(dem, *end) + " is outside " + dem_name(dem) +
                         " (extent " + extent_text(dem) +
                         "); give both dam ends in the DEM's CRS, on the banks inside the DEM");
    if ((dam.b - dam.a).norm() <= 1e-9 * std::max(dem.geo.pixel_width(), dem.geo.pixel_height()))
      throw InputError("dam from " + map_point(dem, dam.a) + " to " + map_point(dem, dam.b) +
                       " has zero length; give two different ends X0,Y0,X1,Y1");
    // The fill starts from the seed cell's centre. If the dam passes between the seed point
    // and that centre (or through the centre, which would wall the cell in), the side the user
    // pointed at is not the side that would fill: refuse rather than fill the other side.
    if (segments_touch(seed_local, seed_centre, dam.a, dam.b))
      throw InputError("water seed at " + map_point(dem, seed_local) +
                       " is too close to the dam from " + map_point(dem, dam.a) + " to " +
                       map_point(dem, dam.b) + ": the dam crosses its " + seed_cell +
                       "; move the seed into the reservoir, at least one cell away from the dam");
  }

  WaterGrid water;
  water.width = dem.width();
  water.height = dem.height();
  water.cell_area = dem.cell_area();
  water.depth.assign(dem.cell_count(), 0.0);
  water.level = level;
  water.source = "level fill to " + text::format_number(level) + " m from the seed at " +
                 map_point(dem, seed_local) + (dam_local ? " behind a dam" : "");

  // Dam bounding box, to skip the exact test for the steps far from it.
  std::array<double, 4> dam_box{0.0, 0.0, -1.0, -1.0};
  if (dam_local) {
    const double pad = std::max(dem.geo.pixel_width(), dem.geo.pixel_height());
    dam_box = {std::min(dam_local->a.x(), dam_local->b.x()) - pad,
               std::min(dam_local->a.y(), dam_local->b.y()) - pad,
               std::max(dam_local->a.x(), dam_local->b.x()) + pad,
               std::max(dam_local->a.y(), dam_local->b.y()) + pad};
  }
  const auto blocked = [&](const Vec2& from, const Vec2& to) {
    if (!dam_local) return false;
    if (std::max(from.x(), to.x()) < dam_box[0] || std::min(from.x(), to.x()) > dam_box[2] ||
        std::max(from.y(), to.y()) < dam_box[1] || std::min(from.y(), to.y()) > dam_box[3])
      return false;
    return segments_touch(from, to, dam_local->a, dam_local->b);
  };

  // Explicit stack: a recursive fill would overflow the call stack on a large reservoir
  // (millions of cells). `queued` marks cells already on the stack or filled, so each cell is
  // pushed at most once. A fillable neighbour refused by the dam is not marked: it may still be
  // reached around the dam's end.
  std::vector<std::uint8_t> queued(dem.cell_count(), 0);
  std::vector<std::size_t> stack;
  stack.push_back(seed_k);
  queued[seed_k] = 1;
  FillReport r;
  r.seed_col = seed_col;
  r.seed_row = seed_row;
  r.seed_bed = seed_bed;
  constexpr std::array<std::array<int, 2>, 4> kSteps{{{1, 0}, {-1, 0}, {0, 1}, {0, -1}}};
  const int w = dem.width();
  while (!stack.empty()) {
    const std::size_t k = stack.back();
    stack.pop_back();
    const int col = static_cast<int>(k % static_cast<std::size_t>(w));
    const int row = static_cast<int>(k / static_cast<std::size_t>(w));
    water.depth[k] = level - dem.elevation[k];
    if (col == 0 || row == 0 || col == w - 1 || row == dem.height() - 1) ++r.edge_cells;
    const Vec2 centre = dem.geo.cell_centre_local(col, row);
    for (const auto& step : kSteps) {
      const int nc = col + step[0], nr = row + step[1];
      if (nc < 0 || nr < 0 || nc >= w || nr >= dem.height()) continue;
      const std::size_t nk = dem.index(nc, nr);
      if (queued[nk] || !dem.valid[nk] || !(dem.elevation[nk] < level)) continue;
      if (blocked(centre, dem.geo.cell_centre_local(nc, nr))) {
        ++r.dam_blocked_steps;
        continue;
      }
      queued[nk] = 1;
      stack.push_back(nk);
    }
  }

  r.wet_cells = water.wet_cells();
  r.volume_m3 = water.volume();
  r.max_depth_m = water.max_depth();
  log::info("level fill to " + text::format_number(level) + " m from " + seed_cell + ": " +
            std::to_string(r.wet_cells) + " wet cells, volume " +
            text::format_number(r.volume_m3, 6) + " m^3, max depth " +
            text::format_number(r.max_depth_m, 6) + " m");
  if (r.edge_cells > 0)
    log::warning("level fill: the water reaches the edge of " + dem_name(dem) + " in " +
                 std::to_string(r.edge_cells) +
                 " cells; the level may be above the reservoir's rim (the DEM edge holds the "
                 "water as a wall in the run)");
  if (dam_local && r.dam_blocked_steps == 0)
    log::warning("level fill: the dam from " + map_point(dem, dam_local->a) + " to " +
                 map_point(dem, dam_local->b) +
                 " holds nothing back (no wet cell borders it); check its position");
  if (report) *report = r;
  return water;
}

std::size_t clear_nodata_cells(WaterGrid& water, const Dem& dem) {
  if (water.width != dem.width() || water.height != dem.height() ||
      water.depth.size() != dem.cell_count())
    throw InputError("initial water grid (" + std::to_string(water.width) + " x " +
                     std::to_string(water.height) + ") is not on the grid of " + dem_name(dem) +
                     " (" + std::to_string(dem.width()) + " x " + std::to_string(dem.height()) +
                     ")");
  std::size_t dropped = 0;
  for (std::size_t k = 0; k < water.depth.size(); ++k)
    if (!dem.valid[k] && water.depth[k] != 0.0) {
      dropped += water.depth[k] > 0.0 ? 1 : 0;
      water.depth[k] = 0.0;
    }
  if (dropped > 0)
    log::warning("initial water (" + water.source + "): " + std::to_string(dropped) +
                 " wet cells lie on nodata cells of " + dem_name(dem) + " and were set dry");
  return dropped;
}

}  // namespace sphflood::setup
