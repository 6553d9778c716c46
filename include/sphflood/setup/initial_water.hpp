// Initial water on the DEM grid: a level fill from a seed point (optionally behind a dam line).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/terrain/dem.hpp"

namespace sphflood::setup {

// A straight line segment in local coordinates (m, relative to the GeoReference origin).
struct Segment {
  Vec2 a{0.0, 0.0};
  Vec2 b{0.0, 0.0};
};

// Water depth per DEM cell, in the Dem's own cell order (Dem::index: row-major, row 0 first as
// stored, i.e. the north row). A cell is wet when depth > 0.
struct WaterGrid {
  int width = 0;
  int height = 0;
  double cell_area = 0.0;         // m^2 (the DEM's pixel width x height)
  std::vector<double> depth;      // m, >= 0
  // Set by a level fill: the still free-surface elevation (m). Seeding can then use
  // d = level - b(x) at each particle instead of the depth of the cell it falls in.
  std::optional<double> level;
  std::string source;             // how the water was made, for messages and the run record

  std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width) +
           static_cast<std::size_t>(col);
  }
  std::size_t wet_cells() const;  // cells with depth > 0
  double volume() const;          // sum of depth * cell_area, m^3
  double max_depth() const;       // m (0 when dry)
};

// What a level fill found, besides the grid itself.
struct FillReport {
  int seed_col = -1, seed_row = -1;  // DEM cell of the seed
  double seed_bed = 0.0;             // m, bed elevation of that cell
  std::size_t wet_cells = 0;
  double volume_m3 = 0.0;
  double max_depth_m = 0.0;
  // Wet cells on the outer row/column of the DEM: the water reaches the raster edge, so the
  // level is probably above the reservoir's rim (the DEM edge becomes a wall in the run).
  std::size_t edge_cells = 0;
  // Steps between two fillable neighbours refused because they cross the dam. 0 with a dam
  // given means the dam did not hold anything back (misplaced, or not reached by the water).
  std::size_t dam_blocked_steps = 0;
};

// Level fill [flood fill of the still-water lake]: starting from the DEM cell containing
// `seed_local`, every cell reachable through a chain of 4-connected neighbours (sharing an
// edge) whose valid bed b satisfies b < level becomes wet with depth = level - b; every other
// cell stays dry (depth 0). Nodata cells are never wet and never passed through.
//
// Why 4-connectivity: water passes between cells through the edge they share. With
// 8-connectivity a lake would leak through a diagonal ridge of dry cells (two dry cells
// touching at a corner between two wet ones), which is the DEM's only way to draw a thin
// diagonal bank; 4-connectivity under-fills at worst, never floods a valley behind a bank.
//
// The dam: a step from one cell centre to the neighbouring centre is refused when the
// segment between the two centres touches the dam segment (closed test: touching an end,
// passing through a centre or running along the dam all block, with a relative tolerance
// that only ever blocks more). Because consecutive steps form one continuous polyline, no
// path can cross the dam without one of its steps touching it, whatever the dam's angle, so
// the dam cannot leak through diagonal gaps or where it passes exactly through cell centres.
// Cells whose centre lies on the dam are therefore isolated and stay dry (the dam occupies
// them). The dam only blocks; it does not change the bed.
//
// Uses an explicit stack (no recursion): O(cells) time, one byte per cell of extra memory.
// InputError, with map coordinates, when: level is not finite; the seed is outside the DEM,
// on a nodata cell, on a cell whose bed is at or above the level (the message gives both), or
// so close to the dam that the dam passes between the seed and its cell's centre (the fill
// would start on the other side); a dam end is outside the DEM extent or the dam has zero
// length. Logs the wet cell count, volume and maximum depth at info level, and a warning
// when the water reaches the DEM edge or when the dam blocks nothing.
WaterGrid fill_from_seed(const terrain::Dem& dem, double level, Vec2 seed_local,
                         std::optional<Segment> dam_local, FillReport* report = nullptr);

// Sets the depth of every nodata DEM cell to 0 (nodata is never wet) and returns how many wet
// cells were dropped; for depth rasters that cover DEM holes (io::read_initial_depth). A level
// fill needs no such pass. InputError when the grid is not the DEM's size.
std::size_t clear_nodata_cells(WaterGrid& water, const terrain::Dem& dem);

// Closed segment intersection (touching counts) with a tolerance relative to the segment
// lengths; used for the dam test and exposed for tests.
bool segments_touch(const Vec2& p, const Vec2& q, const Vec2& a, const Vec2& b);

}  // namespace sphflood::setup
