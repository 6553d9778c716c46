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
  std::span<const double> x, y, mass, rho, h, u, v, conc;
};

// At a point p:
//   depth d(p) = sum_j (m_j / rho_w) W(|p - x_j|, h_j)       (the SPH depth itself, unnormalised)
//   f(p)      = sum_j V_j f_j W / sum_j V_j W,  V_j = m_j / rho_j   (Shepard; f = |v|, C)
// A point is wet when d(p) >= dry_depth; C and speed are only defined there. Shepard values are
// convex combinations of the particles' values, so 0 <= C(p) <= max_j C_j.
struct PointSample {
  bool wet = false;
  double depth = 0.0, speed = 0.0, conc = 0.0;  // m, m/s, kg/m^3
};

// Samples every pixel centre of `grid`; buffers are reused between calls.
class GridSampler {
 public:
  GridSampler(const terrain::GeoReference& grid, double dry_depth);

  void sample(const ParticleFields& p);

  const terrain::GeoReference& grid() const { return grid_; }
  std::size_t size() const { return depth_.size(); }
  bool wet(std::size_t k) const { return wet_[k] != 0; }
  double depth(std::size_t k) const { return depth_[k]; }
  double speed(std::size_t k) const { return speed_[k]; }
  double conc(std::size_t k) const { return conc_[k]; }

 private:
  terrain::GeoReference grid_;
  double dry_depth_;
  std::vector<double> depth_, weight_, speed_, conc_;
  std::vector<std::uint8_t> wet_;
};

// One point (gauges); O(N).
PointSample sample_point(const ParticleFields& p, Vec2 point_local, double dry_depth);

}  // namespace sphflood::io
