// Water depth, speed and concentration from the particles at pixel centres and at gauge points.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/terrain/geo_reference.hpp"

namespace sphflood::io {

// The fluid particles as the samplers need them (local coordinates of the grid's origin).
struct ParticleFields {
  std::span<const double> x, y, mass, rho, h, h0, u, v, conc, bed;
};

// At a point p with bed elevation b(p) (from the DEM grid):
//   s(p)   = sum_j (m_j / rho_w) W(|p - x_j|, H_j)          (the SPH depth sum, unnormalised)
//   eta(p) = sum_j V_j (b_j + d_j) W / sum_j V_j W           (the water surface, Shepard)
//   f(p)   = sum_j V_j f_j W / sum_j V_j W,  V_j = m_j / rho_j   (f = |v|, C)
// with H_j = min(h_j, 2 h0_j): an isolated particle at a wet/dry front whose h has grown would
// otherwise paint a disc of radius 4 h0 and more. The point is wet when s(p) reaches a tenth of
// the dry depth (a particle is near) and the surface stands at least dry_depth above the bed
// there; its depth is eta(p) - b(p). On a slope this keeps the water off the banks above the
// surface, which the raw SPH sum smears onto them. Shepard values are convex combinations of
// the particles' values, so 0 <= C(p) <= max_j C_j.
struct PointSample {
  bool wet = false;
  double depth = 0.0, speed = 0.0, conc = 0.0;  // m, m/s, kg/m^3
};

// Samples every pixel centre of `grid`; buffers are reused between calls.
class GridSampler {
 public:
  // `bed` holds b at every pixel centre (NaN: never wet).
  GridSampler(const terrain::GeoReference& grid, std::vector<double> bed, double dry_depth);

  void sample(const ParticleFields& p);

  const terrain::GeoReference& grid() const { return grid_; }
  std::size_t size() const { return depth_.size(); }
  bool wet(std::size_t k) const { return wet_[k] != 0; }
  double depth(std::size_t k) const { return depth_[k]; }
  double speed(std::size_t k) const { return speed_[k]; }
  double conc(std::size_t k) const { return conc_[k]; }

 private:
  terrain::GeoReference grid_;
  std::vector<double> bed_;
  double dry_depth_;
  std::vector<double> depth_, weight_, surface_, speed_, conc_;
  std::vector<std::uint8_t> wet_;
};

// One point with bed elevation `bed` (gauges); O(N).
PointSample sample_point(const ParticleFields& p, Vec2 point_local, double bed, double dry_depth);

}  // namespace sphflood::io
