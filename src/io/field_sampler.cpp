// Scatter-form SPH sampling of depth (unnormalised) and Shepard-normalised speed and C.
#include "sphflood/io/field_sampler.hpp"

#include <algorithm>
#include <cmath>

#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::io {

using Kernel = kernels::CubicSpline2D;

GridSampler::GridSampler(const terrain::GeoReference& grid, double dry_depth)
    : grid_(grid), dry_depth_(dry_depth) {
  const std::size_t cells = static_cast<std::size_t>(grid.width) * grid.height;
  depth_.resize(cells);
  weight_.resize(cells);
  speed_.resize(cells);
  conc_.resize(cells);
  wet_.resize(cells);
}

void GridSampler::sample(const ParticleFields& p) {
  std::fill(depth_.begin(), depth_.end(), 0.0);
  std::fill(weight_.begin(), weight_.end(), 0.0);
  std::fill(speed_.begin(), speed_.end(), 0.0);
  std::fill(conc_.begin(), conc_.end(), 0.0);
  const int w = grid_.width, hgt = grid_.height;
  const auto& gt = grid_.geotransform;
  const double px = gt[1], py = gt[5];  // non-rotated grids (the DEM reader refuses rotation)
  for (std::size_t j = 0; j < p.x.size(); ++j) {
    const double hj = p.h[j], radius = Kernel::kSupport * hj;
    const double xj = p.x[j], yj = p.y[j];
    // Pixel-centre ranges within the support (centres at integer + 0.5 pixel coordinates).
    const Vec2 a = grid_.pixel_of_local(Vec2(xj - radius, yj - radius));
    const Vec2 b = grid_.pixel_of_local(Vec2(xj + radius, yj + radius));
    const int c0 = std::max(0, static_cast<int>(std::ceil(std::min(a.x(), b.x()) - 0.5)));
    const int c1 = std::min(w - 1, static_cast<int>(std::floor(std::max(a.x(), b.x()) - 0.5)));
    const int r0 = std::max(0, static_cast<int>(std::ceil(std::min(a.y(), b.y()) - 0.5)));
    const int r1 = std::min(hgt - 1, static_cast<int>(std::floor(std::max(a.y(), b.y()) - 0.5)));
    if (c0 > c1 || r0 > r1) continue;
    const double volume = p.mass[j] / p.rho[j], water = p.mass[j] / kWaterDensity;
    const double speed = std::hypot(p.u[j], p.v[j]), c = p.conc[j];
    for (int row = r0; row <= r1; ++row) {
      const double cy = gt[3] + (row + 0.5) * py - grid_.origin.y();
      for (int col = c0; col <= c1; ++col) {
        const double cx = gt[0] + (col + 0.5) * px - grid_.origin.x();
        const double kw = Kernel::value(std::hypot(cx - xj, cy - yj), hj);
        if (kw <= 0.0) continue;
        const std::size_t k = static_cast<std::size_t>(row) * w + col;
        depth_[k] += water * kw;
        weight_[k] += volume * kw;
        speed_[k] += volume * kw * speed;
        conc_[k] += volume * kw * c;
      }
    }
  }
  for (std::size_t k = 0; k < depth_.size(); ++k) {
    wet_[k] = depth_[k] >= dry_depth_ && weight_[k] > 0.0;
    if (wet_[k]) {
      speed_[k] /= weight_[k];
      conc_[k] /= weight_[k];
    } else {
      speed_[k] = conc_[k] = 0.0;
    }
  }
}

PointSample sample_point(const ParticleFields& p, Vec2 q, double dry_depth) {
  double depth = 0.0, weight = 0.0, speed = 0.0, conc = 0.0;
  for (std::size_t j = 0; j < p.x.size(); ++j) {
    const double kw = Kernel::value(std::hypot(q.x() - p.x[j], q.y() - p.y[j]), p.h[j]);
    if (kw <= 0.0) continue;
    const double vw = p.mass[j] / p.rho[j] * kw;
    depth += p.mass[j] / kWaterDensity * kw;
    weight += vw;
    speed += vw * std::hypot(p.u[j], p.v[j]);
    conc += vw * p.conc[j];
  }
  PointSample s;
  s.depth = depth;
  s.wet = depth >= dry_depth && weight > 0.0;
  if (s.wet) {
    s.speed = speed / weight;
    s.conc = conc / weight;
  }
  return s;
}

}  // namespace sphflood::io
