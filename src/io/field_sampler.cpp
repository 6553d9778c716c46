// Scatter-form SPH sampling of depth (unnormalised) and Shepard-normalised speed and C.
#include "sphflood/io/field_sampler.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::io {

using Kernel = kernels::CubicSpline2D;

namespace {
// Below this many cells in the particles' boxes a step's scatter is a fraction of a millisecond:
// one strip, no thread team (a team costs microseconds on idle cores, milliseconds when they are
// oversubscribed).
constexpr double kParallelCells = 65536.0;
constexpr std::size_t kParallelParticles = 2048;
constexpr int kStripsPerThread = 4;  // dynamic claims even out strips whose work was misjudged
constexpr int kLanes = 4;  // doubles per vector of the weight loop (AVX2 width; AVX-512 runs two)

// |v| by sqrt rather than hypot (several times faster; flood speeds cannot overflow), the same
// in the grid's splats and in the point samples of gauges and receptors.
inline double flow_speed(double u, double v) { return std::sqrt(u * u + v * v); }
}  // namespace

GridSampler::GridSampler(const terrain::GeoReference& grid, std::vector<double> bed, double dry_depth,
                         SurfaceEstimate estimate)
    : grid_(grid), bed_(std::move(bed)), dry_depth_(dry_depth), estimate_(estimate) {
  const std::size_t cells = static_cast<std::size_t>(grid.width) * grid.height;
  bed_.resize(cells, std::numeric_limits<double>::quiet_NaN());
  depth_.resize(cells);
  weight_.resize(cells);
  surface_.resize(cells);
  speed_.resize(cells);
  u_.resize(cells);
  v_.resize(cells);
  conc_.resize(cells);
  wet_.resize(cells);
  stamp_.resize(cells);
}

void GridSampler::make_splats(const ParticleFields& p) {
  const std::size_t n = p.x.size();
  splats_.resize(n);
  box_rows_.resize(n);
  const int w = grid_.width, hgt = grid_.height;
#pragma omp parallel for schedule(static) if (n >= kParallelParticles)
  for (std::size_t j = 0; j < n; ++j) {
    Splat& s = splats_[j];
    const double hj = sampling_h(p, j, estimate_), radius = Kernel::kSupport * hj;
    const double xj = p.x[j], yj = p.y[j];
    // Pixel-centre ranges within the support (centres at integer + 0.5 pixel coordinates).
    const Vec2 a = grid_.pixel_of_local(Vec2(xj - radius, yj - radius));
    const Vec2 b = grid_.pixel_of_local(Vec2(xj + radius, yj + radius));
    s.c0 = std::max(0, static_cast<int>(std::ceil(std::min(a.x(), b.x()) - 0.5)));
    s.c1 = std::min(w - 1, static_cast<int>(std::floor(std::max(a.x(), b.x()) - 0.5)));
    s.r0 = std::max(0, static_cast<int>(std::ceil(std::min(a.y(), b.y()) - 0.5)));
    s.r1 = std::min(hgt - 1, static_cast<int>(std::floor(std::max(a.y(), b.y()) - 0.5)));
    if (s.c0 > s.c1) s.r0 = 1, s.r1 = 0;
    box_rows_[j] = {s.r0, s.r1};
    s.x = xj;
    s.y = yj;
    s.h = hj;
    s.volume = p.mass[j] / p.rho[j];
    s.water = p.mass[j] / kWaterDensity;
    s.speed = flow_speed(p.u[j], p.v[j]);
    s.u = p.u[j];
    s.v = p.v[j];
    s.conc = p.conc[j];
    s.eta = p.bed[j] + p.rho[j] / kWaterDensity;  // b_j + d_j
  }
}

// Row strips of about equal work (cells in the particles' boxes, counted per row in parallel:
// integer counts, so the sums are exact in any order).
void GridSampler::cut_strips(std::size_t strips) {
  const int hgt = grid_.height;
  row_work_.assign(static_cast<std::size_t>(hgt) + 1, 0.0);
  double* const work = row_work_.data();
  const auto n = static_cast<std::ptrdiff_t>(splats_.size());
#pragma omp parallel for schedule(static) reduction(+ : work[:hgt + 1]) if (splats_.size() >= kParallelParticles)
  for (std::ptrdiff_t j = 0; j < n; ++j) {
    const Splat& sp = splats_[j];
    if (sp.r0 > sp.r1) continue;
    work[sp.r0] += sp.c1 - sp.c0 + 1;
    work[sp.r1 + 1] -= sp.c1 - sp.c0 + 1;
  }
  double per_row = 0.0, total = 0.0;
  for (int r = 0; r < hgt; ++r) {
    per_row += row_work_[r];
    total += per_row;
    row_work_[r] = total;  // cells in rows 0 .. r
  }
  if (total < kParallelCells) strips = 1;
  strips = std::min(strips, static_cast<std::size_t>(std::max(hgt, 1)));
  strip_first_row_.assign(strips + 1, hgt);
  strip_first_row_[0] = 0;
  int row = 0;
  for (std::size_t s = 1; s < strips; ++s) {
    const double target = total * static_cast<double>(s) / static_cast<double>(strips);
    while (row < hgt && row_work_[row] < target) ++row;
    strip_first_row_[s] = std::max(row, strip_first_row_[s - 1]);
  }
  strip_particles_.resize(strips);
  reached_.resize(strips);
}

// The particles whose boxes overlap strip s, in ascending index: one pass over the boxes' rows
// by the strip's own thread.
void GridSampler::collect_strip(std::size_t s) {
  const int row_begin = strip_first_row_[s], row_end = strip_first_row_[s + 1];
  auto& list = strip_particles_[s];
  list.clear();
  for (std::size_t j = 0; j < box_rows_.size(); ++j) {
    const auto [r0, r1] = box_rows_[j];
    if (r0 < row_end && r1 >= row_begin && r0 <= r1) list.push_back(static_cast<std::uint32_t>(j));
  }
}

// Strip s: the sums of its particles in ascending index on its rows, then the samples of the
// cells reached. Per row of a particle's box the weights come first, in a loop the compiler
// vectorises (sqrt, not hypot, and the kernel at one h: W = w_scale f(r / h)); the cells with
// W > 0 are one run of columns (r grows monotonically away from the particle), summed as a run.
template <bool kVelocity>
void GridSampler::scatter_strip(std::size_t s) {
  const int w = grid_.width;
  const int row_begin = strip_first_row_[s], row_end = strip_first_row_[s + 1];
  const auto& gt = grid_.geotransform;
  const double px = gt[1], py = gt[5];  // non-rotated grids (the DEM reader refuses rotation)
  auto& reached = reached_[s];
  reached.clear();
  std::vector<double> weights;
  for (const std::uint32_t j : strip_particles_[s]) {
    const Splat& sp = splats_[j];
    const Kernel::AtH kernel(sp.h);
    const int columns = sp.c1 - sp.c0 + 1;
    // Weights for whole vectors of columns: a box is a few cells wide, and a remainder loop
    // would run most of them one lane at a time. The lanes past the box are never read.
    const int lanes = (columns + kLanes - 1) / kLanes * kLanes;
    weights.resize(static_cast<std::size_t>(lanes));
    double* const kw = weights.data();
    // Locals, so that the stores to kw cannot alias them and the loop vectorises.
    const double x0 = gt[0], ox = grid_.origin.x(), xj = sp.x, w_scale = kernel.w_scale, inv_h = kernel.inv_h;
    const int c0 = sp.c0;
    for (int row = std::max(sp.r0, row_begin); row <= std::min(sp.r1, row_end - 1); ++row) {
      const double cy = gt[3] + (row + 0.5) * py - grid_.origin.y();
      const double dy2 = (cy - sp.y) * (cy - sp.y);
      for (int i = 0; i < lanes; ++i) {
        const double dx = x0 + (c0 + i + 0.5) * px - ox - xj;
        kw[i] = w_scale * Kernel::shape(std::sqrt(dx * dx + dy2) * inv_h);
      }
      int a = 0, b = columns - 1;
      while (a <= b && !(kw[a] > 0.0)) ++a;
      while (b >= a && !(kw[b] > 0.0)) --b;
      if (a > b) continue;
      const std::size_t first = static_cast<std::size_t>(row) * w + sp.c0;
      for (int i = a; i <= b; ++i) {
        const std::size_t k = first + i;
        if (stamp_[k] != sample_count_) {  // first reached in this sample
          stamp_[k] = sample_count_;
          depth_[k] = weight_[k] = surface_[k] = speed_[k] = conc_[k] = 0.0;
          if constexpr (kVelocity) u_[k] = v_[k] = 0.0;
          for (auto& c : species_conc_) c[k] = 0.0;
          reached.push_back(k);
        }
      }
      double *depth = depth_.data() + first, *weight = weight_.data() + first, *surface = surface_.data() + first,
             *speed = speed_.data() + first, *u = u_.data() + first, *v = v_.data() + first,
             *conc = conc_.data() + first;
      for (int i = a; i <= b; ++i) {
        const double vw = sp.volume * kw[i];
        depth[i] += sp.water * kw[i];
        weight[i] += vw;
        surface[i] += vw * sp.eta;
        speed[i] += vw * sp.speed;
        conc[i] += vw * sp.conc;
        if constexpr (kVelocity) {
          u[i] += vw * sp.u;
          v[i] += vw * sp.v;
        }
      }
      for (std::size_t q = 0; q < species_.size(); ++q) {
        double* sc = species_conc_[q].data() + first;
        const double cj = species_[q][j];
        for (int i = a; i <= b; ++i) sc[i] += sp.volume * kw[i] * cj;
      }
    }
  }
  finish_cells<kVelocity>(reached);
}

// The cells a strip reached: Shepard averages of the sums (or the depth sum), or zero where dry.
template <bool kVelocity>
void GridSampler::finish_cells(const std::vector<std::size_t>& reached) {
  const bool shepard = estimate_ != SurfaceEstimate::kDepthSum;
  for (const std::size_t k : reached) {
    const bool near = depth_[k] >= (shepard ? 0.1 * dry_depth_ : dry_depth_) && weight_[k] > 0.0;
    const double d = !near ? 0.0 : shepard ? surface_[k] / weight_[k] - bed_[k] : depth_[k];
    wet_[k] = near && d >= dry_depth_ && !std::isnan(bed_[k]);
    if (wet_[k]) {
      depth_[k] = d;
      speed_[k] /= weight_[k];
      conc_[k] /= weight_[k];
      if constexpr (kVelocity) u_[k] /= weight_[k], v_[k] /= weight_[k];
      for (auto& c : species_conc_) c[k] /= weight_[k];
    } else {
      depth_[k] = speed_[k] = conc_[k] = 0.0;
      if constexpr (kVelocity) u_[k] = v_[k] = 0.0;
      for (auto& c : species_conc_) c[k] = 0.0;
    }
  }
}

void GridSampler::sample(const ParticleFields& p, const StripVisitor& visit, Fields fields) {
  if (++sample_count_ == 0) {  // the stamps wrapped around: no cell is current
    std::fill(stamp_.begin(), stamp_.end(), 0u);
    sample_count_ = 1;
  }
  species_ = p.species;
  species_conc_.resize(species_.size());
  for (auto& c : species_conc_) c.resize(depth_.size());
  make_splats(p);
  cut_strips(static_cast<std::size_t>(kStripsPerThread * omp_get_max_threads()));
  const auto strips = static_cast<std::ptrdiff_t>(strip_particles_.size());
  velocity_ = fields == Fields::kWithVelocity;
  // One thread team per sample: the visitor (the envelopes) runs in the same parallel loop.
#pragma omp parallel for schedule(dynamic, 1) if (strips > 1)
  for (std::ptrdiff_t s = 0; s < strips; ++s) {
    collect_strip(static_cast<std::size_t>(s));
    if (velocity_)
      scatter_strip<true>(static_cast<std::size_t>(s));
    else
      scatter_strip<false>(static_cast<std::size_t>(s));
    if (visit) visit(reached_[s]);
  }
}

namespace {
constexpr std::size_t kRun = 256;  // particles per run of ParticleBins
}  // namespace

void ParticleBins::build(const ParticleFields& p) {
  const std::size_t n = p.x.size();
  x_ = p.x;
  y_ = p.y;
  reach_.resize(n);
  runs_.resize((n + kRun - 1) / kRun);
  const auto runs = static_cast<std::ptrdiff_t>(runs_.size());
#pragma omp parallel for schedule(static) if (n >= kParallelParticles)
  for (std::ptrdiff_t r = 0; r < runs; ++r) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    Box b{kInf, -kInf, kInf, -kInf};
    for (std::size_t j = static_cast<std::size_t>(r) * kRun; j < std::min(n, (static_cast<std::size_t>(r) + 1) * kRun); ++j) {
      // Wider than 2 H_j by a relative 1e-7: a point the kernel reaches is never outside the box.
      reach_[j] = Kernel::kSupport * sampling_h(p, j) * (1.0 + 1e-7);
      b.x0 = std::min(b.x0, p.x[j] - reach_[j]);
      b.x1 = std::max(b.x1, p.x[j] + reach_[j]);
      b.y0 = std::min(b.y0, p.y[j] - reach_[j]);
      b.y1 = std::max(b.y1, p.y[j] + reach_[j]);
    }
    runs_[static_cast<std::size_t>(r)] = b;
  }
}

void ParticleBins::candidates(Vec2 q, std::vector<std::uint32_t>& out) const {
  out.clear();
  for (std::size_t r = 0; r < runs_.size(); ++r) {
    const Box& b = runs_[r];
    if (q.x() < b.x0 || q.x() > b.x1 || q.y() < b.y0 || q.y() > b.y1) continue;
    for (std::size_t j = r * kRun; j < std::min(x_.size(), (r + 1) * kRun); ++j)
      if (std::abs(q.x() - x_[j]) < reach_[j] && std::abs(q.y() - y_[j]) < reach_[j])
        out.push_back(static_cast<std::uint32_t>(j));
  }
}

PointSample sample_point(const ParticleFields& p, std::span<const std::uint32_t> near, Vec2 q, double bed,
                         double dry_depth) {
  double sum = 0.0, weight = 0.0, surface = 0.0, speed = 0.0, conc = 0.0;
  for (const std::uint32_t j : near) {
    const double kw = Kernel::value(std::hypot(q.x() - p.x[j], q.y() - p.y[j]), sampling_h(p, j));
    if (kw <= 0.0) continue;
    const double vw = p.mass[j] / p.rho[j] * kw;
    sum += p.mass[j] / kWaterDensity * kw;
    weight += vw;
    surface += vw * (p.bed[j] + p.rho[j] / kWaterDensity);
    speed += vw * flow_speed(p.u[j], p.v[j]);
    conc += vw * p.conc[j];
  }
  PointSample s;
  const bool near_water = sum >= 0.1 * dry_depth && weight > 0.0;
  const double d = near_water ? surface / weight - bed : 0.0;
  s.wet = near_water && d >= dry_depth;
  if (s.wet) {
    s.depth = d;
    s.speed = speed / weight;
    s.conc = conc / weight;
  }
  return s;
}

}  // namespace sphflood::io
