// Scatter-form Shepard interpolation of particle fields onto a raster grid.
#include "sphflood/io/grid_interpolator.hpp"

#include <algorithm>
#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::io {

std::vector<RasterGrid> interpolate_to_grid(const terrain::GeoReference& grid_geo,
                                            const ParticleView& particles,
                                            const std::vector<std::span<const double>>& fields) {
  using Kernel = kernels::CubicSpline2D;
  const std::size_t n = particles.x.size();
  if (particles.y.size() != n || particles.volume.size() != n || particles.h.size() != n)
    throw Error(ExitCode::kNumerical, "internal: particle arrays of different lengths");
  for (const auto& f : fields)
    if (f.size() != n) throw Error(ExitCode::kNumerical, "internal: field length mismatch");

  const int w = grid_geo.width, hgt = grid_geo.height;
  const std::size_t cells = static_cast<std::size_t>(w) * hgt;
  std::vector<double> weight(cells, 0.0);
  std::vector<std::vector<double>> sums(fields.size(), std::vector<double>(cells, 0.0));
  const auto& gt = grid_geo.geotransform;

  for (std::size_t j = 0; j < n; ++j) {
    const Vec2 p(particles.x[j], particles.y[j]);
    const double hj = particles.h[j];
    const double radius = Kernel::kSupport * hj;
    const Vec2 a = grid_geo.pixel_of_local(p - Vec2(radius, radius));
    const Vec2 b = grid_geo.pixel_of_local(p + Vec2(radius, radius));
    // Pixel centres sit at integer + 0.5 in pixel coordinates.
    const int c0 = std::max(0, static_cast<int>(std::ceil(std::min(a.x(), b.x()) - 0.5)));
    const int c1 = std::min(w - 1, static_cast<int>(std::floor(std::max(a.x(), b.x()) - 0.5)));
    const int r0 = std::max(0, static_cast<int>(std::ceil(std::min(a.y(), b.y()) - 0.5)));
    const int r1 = std::min(hgt - 1, static_cast<int>(std::floor(std::max(a.y(), b.y()) - 0.5)));
    for (int row = r0; row <= r1; ++row) {
      const double cy = gt[3] + (row + 0.5) * gt[5] - grid_geo.origin.y();
      for (int col = c0; col <= c1; ++col) {
        const double cx = gt[0] + (col + 0.5) * gt[1] - grid_geo.origin.x();
        const double r = std::hypot(cx - p.x(), cy - p.y());
        const double wv = particles.volume[j] * Kernel::value(r, hj);
        if (wv <= 0.0) continue;
        const std::size_t k = static_cast<std::size_t>(row) * w + col;
        weight[k] += wv;
        for (std::size_t f = 0; f < fields.size(); ++f) sums[f][k] += wv * fields[f][j];
      }
    }
  }

  std::vector<RasterGrid> out(fields.size());
  for (std::size_t f = 0; f < fields.size(); ++f) {
    out[f].geo = grid_geo;
    out[f].values.assign(cells, kNodata);
    for (std::size_t k = 0; k < cells; ++k)
      if (weight[k] > 0.0) out[f].values[k] = static_cast<float>(sums[f][k] / weight[k]);
  }
  return out;
}

}  // namespace sphflood::io
