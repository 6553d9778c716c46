// Square-lattice particle seeding over wet DEM cells, lattice-sum masses, bilinear bed.
#include "sphflood/setup/seeding.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::setup {

using terrain::Dem;

const char* depth_sampling_name(DepthSampling s) {
  switch (s) {
    case DepthSampling::kAuto: return "auto";
    case DepthSampling::kCell: return "cell";
    case DepthSampling::kLevel: return "level";
  }
  return "?";
}

double bilinear_bed(const Dem& dem, const Vec2& local) {
  const Vec2 p = dem.geo.pixel_of_local(local);
  const int w = dem.width(), h = dem.height();
  const int own_col = std::clamp(static_cast<int>(std::floor(p.x())), 0, w - 1);
  const int own_row = std::clamp(static_cast<int>(std::floor(p.y())), 0, h - 1);
  const double own = dem.elevation[dem.index(own_col, own_row)];
  // Centres sit at integer + 1/2 in pixel coordinates; the clamps make the value constant
  // beyond the outer centres instead of extrapolating.
  const auto axis = [](double coord, int n, int& i0, int& i1, double& t) {
    const double f = std::clamp(coord - 0.5, 0.0, static_cast<double>(n - 1));
    i0 = std::min(static_cast<int>(std::floor(f)), std::max(n - 2, 0));
    i1 = std::min(i0 + 1, n - 1);
    t = f - i0;
  };
  int c0, c1, r0, r1;
  double tx, ty;
  axis(p.x(), w, c0, c1, tx);
  axis(p.y(), h, r0, r1, ty);
  const std::size_t k00 = dem.index(c0, r0), k10 = dem.index(c1, r0);
  const std::size_t k01 = dem.index(c0, r1), k11 = dem.index(c1, r1);
  // A nodata neighbour has no elevation to interpolate to: keep the cell's own (a step at a
  // hole, as the DEM itself draws it).
  if (!dem.valid[k00] || !dem.valid[k10] || !dem.valid[k01] || !dem.valid[k11]) return own;
  const double top = (1.0 - tx) * dem.elevation[k00] + tx * dem.elevation[k10];
  const double bottom = (1.0 - tx) * dem.elevation[k01] + tx * dem.elevation[k11];
  return (1.0 - ty) * top + ty * bottom;
}

particles::FluidParticles seed_particles(const WaterGrid& water, const Dem& dem, double spacing,
                                         double kappa, double min_depth, DepthSampling sampling,
                                         SeedReport* report) {
  if (!std::isfinite(spacing) || !(spacing > 0.0))
    throw InputError("particle spacing must be a positive length in metres (got " +
                     text::format_number(spacing) + ")");
  if (!std::isfinite(kappa) || !(kappa > 0.0))
    throw InputError("kappa (h = kappa * spacing) must be positive (got " +
                     text::format_number(kappa) + "; 1.2 is usual)");
  if (!std::isfinite(min_depth) || min_depth < 0.0)
    throw InputError("minimum seeding depth must be >= 0 m (got " +
                     text::format_number(min_depth) + ")");
  if (water.width != dem.width() || water.height != dem.height() ||
      water.depth.size() != dem.cell_count() || dem.valid.size() != dem.cell_count())
    throw InputError("initial water grid (" + std::to_string(water.width) + " x " +
                     std::to_string(water.height) + ") is not on the DEM grid (" +
                     std::to_string(dem.width()) + " x " + std::to_string(dem.height()) + ")");
  if (sampling == DepthSampling::kAuto)
    sampling = water.level ? DepthSampling::kLevel : DepthSampling::kCell;
  if (sampling == DepthSampling::kLevel && !water.level)
    throw InputError("depth sampling \"level\" needs a level fill; the initial water (" +
                     water.source + ") has no level: use \"cell\"");

  const auto e = dem.geo.extent();
  const Vec2 lower_left = dem.geo.to_local(Vec2(e[0], e[1]));
  // Number of lattice points whose centre is inside [0, size); the lattice may stop short of the
  // far edge by less than one spacing.
  const auto points = [spacing](double size) {
    const double n = std::ceil(size / spacing - 0.5);
    return static_cast<long>(std::max(n, 0.0));
  };
  const long nx = points(e[2] - e[0]), ny = points(e[3] - e[1]);
  // Visit only the lattice points over the wet cells' bounding box: a small lake on a large DEM
  // at a fine spacing would otherwise cost a pass over the whole raster's lattice.
  double lo_x = INFINITY, lo_y = INFINITY, hi_x = -INFINITY, hi_y = -INFINITY;
  const auto& gt = dem.geo.geotransform;
  for (int row = 0; row < dem.height(); ++row)
    for (int col = 0; col < dem.width(); ++col) {
      if (!(water.depth[dem.index(col, row)] > 0.0)) continue;
      for (int corner = 0; corner < 4; ++corner) {
        const double c = col + (corner & 1), r = row + ((corner >> 1) & 1);
        const Vec2 q = dem.geo.to_local(Vec2(gt[0] + c * gt[1], gt[3] + r * gt[5])) - lower_left;
        lo_x = std::min(lo_x, q.x()), hi_x = std::max(hi_x, q.x());
        lo_y = std::min(lo_y, q.y()), hi_y = std::max(hi_y, q.y());
      }
    }
  // Index range of the points in [lo, hi], one point of margin against rounding (the cell
  // test below decides).
  const auto first = [spacing](double lo) {
    return std::max(0L, static_cast<long>(std::floor(lo / spacing - 0.5)) - 1);
  };
  const auto last = [spacing](double hi, long n) {
    return std::min(n - 1, static_cast<long>(std::ceil(hi / spacing - 0.5)) + 1);
  };
  const bool any_wet = std::isfinite(lo_x);  // else the loops below do nothing
  const long i0 = any_wet ? first(lo_x) : 0, i1 = any_wet ? last(hi_x, nx) : -1;
  const long j0 = any_wet ? first(lo_y) : 0, j1 = any_wet ? last(hi_y, ny) : -1;

  const double s_sum = kernels::lattice_sum<2>(kappa);
  const double area = spacing * spacing;
  const double h = kappa * spacing;
  SeedReport r;
  r.sampling = sampling;
  r.lattice_sum = s_sum;
  r.grid_volume_m3 = water.volume();

  particles::FluidParticles f;
  for (long j = j0; j <= j1; ++j) {
    for (long i = i0; i <= i1; ++i) {
      const Vec2 x = lower_left + Vec2((static_cast<double>(i) + 0.5) * spacing,
                                       (static_cast<double>(j) + 0.5) * spacing);
      const Vec2 p = dem.geo.pixel_of_local(x);
      const int col = static_cast<int>(std::floor(p.x()));
      const int row = static_cast<int>(std::floor(p.y()));
      if (col < 0 || row < 0 || col >= dem.width() || row >= dem.height()) continue;
      const std::size_t k = dem.index(col, row);
      if (!dem.valid[k] || !(water.depth[k] > 0.0)) continue;
      const double d = sampling == DepthSampling::kCell
                           ? water.depth[k]
                           : std::max(0.0, *water.level - bilinear_bed(dem, x));
      if (!(d >= min_depth) || d <= 0.0) {
        ++r.shallow_skipped;
        continue;
      }
      f.add(x.x(), x.y(), kWaterDensity * d * area / s_sum, kWaterDensity * d, h);
      r.lattice_volume_m3 += d * area;
    }
  }
  r.count = f.size();
  r.particle_volume_m3 = r.lattice_volume_m3 / s_sum;
  if (r.count == 0)
    throw InputError("no particle seeded: no point of the " + text::format_number(spacing) +
                     " m lattice falls in a wet cell with depth >= " +
                     text::format_number(min_depth) + " m (initial water: " + water.source +
                     ", " + std::to_string(water.wet_cells()) +
                     " wet cells); use a finer spacing or check the water");
  log::info("seeded " + std::to_string(r.count) + " particles at " +
            text::format_number(spacing) + " m (depth by " + depth_sampling_name(sampling) +
            ", " + std::to_string(r.shallow_skipped) + " points below " +
            text::format_number(min_depth) + " m skipped): particle volume " +
            text::format_number(r.particle_volume_m3, 6) + " m^3, lattice " +
            text::format_number(r.lattice_volume_m3, 6) + " m^3, grid " +
            text::format_number(r.grid_volume_m3, 6) + " m^3");
  if (report) *report = r;
  return f;
}

}  // namespace sphflood::setup
