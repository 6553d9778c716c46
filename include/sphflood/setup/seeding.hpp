// Fluid particles on a square lattice over the wet cells of a WaterGrid.
#pragma once

#include <cstddef>
#include <string>

#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/setup/initial_water.hpp"
#include "sphflood/terrain/dem.hpp"

namespace sphflood::setup {

// How the depth at a lattice point is taken.
enum class DepthSampling {
  kAuto,   // kLevel when the grid carries a level (a level fill), kCell otherwise
  kCell,   // the depth of the DEM cell the point falls in: piecewise constant, the only choice
           // for a depth raster; on a sloping bed the surface is a staircase of cell steps
  kLevel,  // d = level - b(x), b bilinear between the DEM cell centres, clipped at 0: a flat
           // free surface (a lake at rest starts at rest); needs WaterGrid::level
};

struct SeedReport {
  std::size_t count = 0;              // particles made
  std::size_t shallow_skipped = 0;    // lattice points in wet cells with d < min_depth
  DepthSampling sampling = DepthSampling::kCell;  // the one used (never kAuto)
  double lattice_sum = 0.0;           // S = kernels::lattice_sum<2>(kappa)
  double lattice_volume_m3 = 0.0;     // sum of d_p spacing^2 over the particles
  double particle_volume_m3 = 0.0;    // sum of m_p / rho_w = lattice_volume / S
  double grid_volume_m3 = 0.0;        // WaterGrid::volume(), sum of d_c cell_area
};

// One particle per point of the square lattice x = x_ll + (i + 1/2) spacing, y = y_ll + (j + 1/2)
// spacing (x_ll, y_ll: the DEM's lower-left corner in local coordinates, so with spacing = the
// DEM resolution the points are the cell centres) that falls in a valid, wet DEM cell with
// depth d >= min_depth (m). Spacing may be finer or coarser than the DEM cells; a point on a
// cell edge belongs to one cell only, so every lattice column (row) maps to one DEM column
// (row). Each particle: h = kappa spacing, rho_ref = rho_w d and m = rho_w d spacing^2 / S with
// S = kernels::lattice_sum<2>(kappa), so that the SPH summation depth of a uniform lattice is
// exactly d with h = h0 (formulation §1.3; the time loop's initial calibration then removes the
// O(h^2) error where d varies). Particles are at rest with C = 0.
//
// Volume: the particles carry sum m / rho_w = (1 / S) sum d_p spacing^2 (0.2 % above the
// lattice volume at kappa = 1.2, S = 0.9978). With kCell, a spacing s = dx / k (k = 1, 2, ...)
// gives the grid volume exactly (every cell holds k^2 points); any other spacing, coarser ones
// included, counts the cells unevenly and
//   |sum d_p s^2 - sum d_c dx dy| <= (s/2) [ (dy + s) sum_rows TV_r + dx sum_cols TV_c ],
// TV the total variation of the cell depths along a DEM row/column (with the drop to 0 after
// the last cell): the error lives at shores and depth steps (derivation and measurements in
// tests/unit/setup/seeding_test.cpp; 0.2 % at s = 3.7 m, 2.8 % at 13 m on 10 m cells).
// Logs the count and the three volumes at info level.
//
// InputError when spacing or kappa is not a positive finite number, min_depth < 0, the grid
// is not the DEM's size, kLevel is asked for a grid without a level, or no particle results.
particles::FluidParticles seed_particles(const WaterGrid& water, const terrain::Dem& dem,
                                         double spacing, double kappa = 1.2,
                                         double min_depth = 1e-3,
                                         DepthSampling sampling = DepthSampling::kAuto,
                                         SeedReport* report = nullptr);

// Bed elevation at a local point, bilinear between the four surrounding DEM cell centres;
// constant beyond the outer centres (half a cell at the raster edge) and the containing cell's
// own elevation when one of the four is nodata. The point must be inside the DEM extent and
// its own cell valid.
double bilinear_bed(const terrain::Dem& dem, const Vec2& local);

const char* depth_sampling_name(DepthSampling s);  // "auto" | "cell" | "level"

}  // namespace sphflood::setup
