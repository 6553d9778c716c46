// Particle-to-grid interpolation: Shepard-normalised SPH sums at pixel centres.
#pragma once

#include <span>
#include <vector>

#include "sphflood/io/raster_writer.hpp"

namespace sphflood::io {

// Particle positions in local coordinates (the grid's GeoReference origin), volumes
// V_j = m_j / rho_j (m^2 in 2-D) and smoothing lengths h_j.
struct ParticleView {
  std::span<const double> x, y, volume, h;
};

// For every pixel centre p and every field f:
//   f(p) = sum_j V_j f_j W(|p - x_j|, h_j) / sum_j V_j W(|p - x_j|, h_j)
// (cubic spline, 2-D). Pixels that no particle's support reaches get kNodata.
// Each particle scatters into the pixels within 2 h_j, so the cost is O(N (h/dx)^2).
// Returns one grid per field, all on `grid_geo`.
std::vector<RasterGrid> interpolate_to_grid(const terrain::GeoReference& grid_geo,
                                            const ParticleView& particles,
                                            const std::vector<std::span<const double>>& fields);

}  // namespace sphflood::io
