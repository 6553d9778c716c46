// Scatter-form SPH sampling of depth (unnormalised) and Shepard-normalised speed and C.
#include "sphflood/io/field_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::io {

using Kernel = kernels::CubicSpline2D;

GridSampler::GridSampler(const terrain::GeoReference& grid, std::vector<double> bed, double dry_depth)
    : grid_(grid), bed_(std::move(bed)), dry_depth_(dry_depth) {
  const std::size_t cells = static_cast<std::size_t>(grid.width) * grid.height;
  bed_.resize(cells, std::numeric_limits<double>::quiet_NaN());
  depth_.resize(cells);
  weight_.resize(cells);
  surface_.resize(cells);
  speed_.resize(cells);
  conc_.resize(cells);
  wet_.resize(cells);
}

void GridSampler::sample(const ParticleFields& p) {
  std::fill(depth_.begin(), depth_.end(), 0.0);
  std::fill(weight_.begin(), weight_.end(), 0.0);
  std::fill(surface_.begin(), surface_.end(), 0.0);
  std::fill(speed_.begin(), speed_.end(), 0.0);
  std::fill(conc_.begin(), conc_.end(), 0.0);
  const int w = grid_.width, hgt = grid_.height;
  const auto& gt = grid_.geotransform;
  const double px = gt[1], py = gt[5];  // non-rotated grids (the DEM reader refuses rotation)
  for (std::size_t j = 0; j < p.x.size(); ++j) {
    const double hj = std::min(p.h[j], 2.0 * p.h0[j]), radius = Kernel::kSupport * hj;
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
    const double eta = p.bed[j] + p.rho[j] / kWaterDensity;  // b_j + d_j
    for (int row = r0; row <= r1; ++row) {
      const double cy = gt[3] + (row + 0.5) * py - grid_.origin.y();
      for (int col = c0; col <= c1; ++col) {
        const double cx = gt[0] + (col + 0.5) * px - grid_.origin.x();
        const double kw = Kernel::value(std::hypot(cx - xj, cy - yj), hj);
        if (kw <= 0.0) continue;
        const std::size_t k = static_cast<std::size_t>(row) * w + col;
        depth_[k] += water * kw;
        weight_[k] += volume * kw;
        surface_[k] += volume * kw * eta;
        speed_[k] += volume * kw * speed;
        conc_[k] += volume * kw * c;
      }
    }
  }
  for (std::size_t k = 0; k < depth_.size(); ++k) {
    const bool near = depth_[k] >= 0.1 * dry_depth_ && weight_[k] > 0.0;
    const double d = near ? surface_[k] / weight_[k] - bed_[k] : 0.0;  // NaN bed: not wet
    wet_[k] = near && d >= dry_depth_;
    if (wet_[k]) {
      depth_[k] = d;
      speed_[k] /= weight_[k];
      conc_[k] /= weight_[k];
    } else {
      depth_[k] = speed_[k] = conc_[k] = 0.0;
    }
  }
}

PointSample sample_point(const ParticleFields& p, Vec2 q, double bed, double dry_depth) {
  double sum = 0.0, weight = 0.0, surface = 0.0, speed = 0.0, conc = 0.0;
  for (std::size_t j = 0; j < p.x.size(); ++j) {
    const double kw = Kernel::value(std::hypot(q.x() - p.x[j], q.y() - p.y[j]), std::min(p.h[j], 2.0 * p.h0[j]));
    if (kw <= 0.0) continue;
    const double vw = p.mass[j] / p.rho[j] * kw;
    sum += p.mass[j] / kWaterDensity * kw;
    weight += vw;
    surface += vw * (p.bed[j] + p.rho[j] / kWaterDensity);
    speed += vw * std::hypot(p.u[j], p.v[j]);
    conc += vw * p.conc[j];
  }
  PointSample s;
  const bool near = sum >= 0.1 * dry_depth && weight > 0.0;
  const double d = near ? surface / weight - bed : 0.0;
  s.wet = near && d >= dry_depth;
  if (s.wet) {
    s.depth = d;
    s.speed = speed / weight;
    s.conc = conc / weight;
  }
  return s;
}

}  // namespace sphflood::io
