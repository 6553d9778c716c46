// Closed wall polylines along the faces between valid DEM cells and nodata cells or the edge.
#pragma once

#include <vector>

#include "sphflood/boundaries/open_boundary.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/terrain/dem.hpp"

namespace sphflood::boundaries {

// The boundary of the valid (wet-capable) part of a DEM as closed polylines in local
// coordinates, for VirtualWalls [formulation §4.1]:
//  * every face between a valid cell and a nodata cell or the raster edge is a wall; faces lie
//    half a cell from the valid cell centres: cell (col, row) spans
//    cell_centre_local(col, row) +- half a pixel step along each raster axis;
//  * consecutive collinear faces are joined, so the polyline vertices are exactly the corners
//    of the valid region;
//  * each polyline is oriented with the valid cells on its left (WallPolyline::side = kLeft,
//    closed), so the outer boundary of a valid region runs counter-clockwise (positive
//    signed area) and the boundary of a nodata hole inside it runs clockwise (negative);
//  * corner-touching cells: valid cells are connected only through faces (4-connectivity),
//    nodata cells also through corners (8-connectivity). Where two valid cells meet only at a
//    corner the trace turns so as to stay with the same valid cell, so two boundaries touch at
//    that grid node but never cross, and the diagonal gap between the valid cells is walled
//    off (no leak through a zero-width opening). Two nodata cells meeting at a corner belong to
//    one hole whose polyline passes that node twice.
// Polylines are ordered by decreasing signed area (outer boundaries, largest first, then holes).
// A DEM without valid cells gives no polylines. Rotated geotransforms are handled (the faces
// follow the raster axes). Throws InputError when the validity mask does not match the grid
// size or the geotransform is degenerate.
std::vector<WallPolyline> dem_wall_polylines(const terrain::Dem& dem);

// Opens the walls where open boundaries are: every part of a wall that lies in a boundary's gate
// - the rectangle -behind <= x' <= ahead, 0 <= y' <= L of its frame (OpenBoundary::local), i.e.
// on the line, in its buffer strip and just in front of it - is removed, so water crosses the
// line into the buffer zone instead of meeting a wall there. A closed polyline that loses a
// part becomes open polylines (the remaining runs, in order, with the same fluid side). Walls
// away from every gate come back unchanged.
std::vector<WallPolyline> open_gates(const std::vector<WallPolyline>& walls, const std::vector<OpenBoundary>& gates,
                                     double ahead, double behind);

// Signed area of a closed polygon (shoelace formula), positive when counter-clockwise, m^2.
double signed_area(const std::vector<Vec2>& polygon);

}  // namespace sphflood::boundaries
