// SweSolver's ghost rows after the fluid: mirror and periodic images, the private ghosts of
// virtual walls, and the open boundaries' buffer rows; refreshed with the fluid's state.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::swe {

void SweSolver::strip_ghosts(particles::FluidParticles& f) {
  // Only rows that are ghosts are dropped: after a compaction (removals) the set is already
  // shorter than n_fluid_ and must not grow back.
  if (!ghost_source_.empty() || n_buffer_rows_ > 0) f.resize(f.size() - ghost_source_.size() - n_buffer_rows_);
  n_buffer_rows_ = 0;
  ghost_source_.clear();
  ghost_ax_.clear();
  ghost_ay_.clear();
  ghost_sx_.clear();
  ghost_sy_.clear();
  row_source_.resize(std::min(row_source_.size(), f.size()));
}

namespace {

// One axis of a ghost transform: c' = a + s c (s = -1 mirror, s = +1 periodic translation).
struct AxisImage {
  double a;
  double s;
};

// The non-identity images of coordinate c along one axis: mirrors at the walls in reach, or
// (periodic axis, no walls) translations by +L near the lower side and -L near the upper.
// At most two: an axis has either walls or periodicity.
int axis_images(double c, double wall_lo, double wall_hi, bool periodic, double lo, double hi,
                double reach, AxisImage (&out)[2]) {
  int n = 0;
  if (wall_lo == wall_lo && c - wall_lo < reach) out[n++] = {2.0 * wall_lo, -1.0};
  if (wall_hi == wall_hi && wall_hi - c < reach) out[n++] = {2.0 * wall_hi, -1.0};
  if (periodic) {
    if (c - lo < reach) out[n++] = {hi - lo, 1.0};
    if (hi - c < reach) out[n++] = {lo - hi, 1.0};
  }
  return n;
}

void check_inside(const char* axis, std::size_t i, double c, double lo, double hi) {
  if (c >= lo && c < hi) return;
  std::ostringstream m;
  m << "fluid particle " << i << " at " << axis << " = " << c
    << " m lies outside the periodic box [" << lo << ", " << hi
    << ") m (wrap positions with boundaries::wrap before prepare)";
  throw InputError(m.str());
}

// The images of one particle: every combination of {identity, the images of x} x {identity,
// the images of y} except identity x identity: mirrors across walls (x' = 2 x_w - x), periodic
// translations (x' = x +- L), and both near a corner.
struct GhostImages {
  AxisImage x[2], y[2];
  int nx = 0, ny = 0;
  std::size_t count() const { return static_cast<std::size_t>(nx + ny + nx * ny); }
};

}  // namespace

void SweSolver::add_ghosts(particles::FluidParticles& f) {
  const bool parallel = n_fluid_ > kParallelMin;
  row_source_.resize(n_fluid_);
#pragma omp parallel for if (parallel) schedule(static)
  for (std::size_t i = 0; i < n_fluid_; ++i) row_source_[i] = static_cast<std::int32_t>(i);
  if (!walls_.any() && !periodic_.x && !(periodic_.y && p_.dim == 2)) return;
  double h_max = 0.0;
#pragma omp parallel for if (parallel) schedule(static) reduction(max : h_max)
  for (std::size_t i = 0; i < n_fluid_; ++i) h_max = std::max(h_max, f.h[i]);
  // A ghost matters to every fluid particle whose (or whose source's) support reaches it, so
  // the reach uses the largest h: 2 margin h_max from the wall or periodic side.
  const double reach = 2.0 * p_.search_margin * h_max;
  check_periodic_layout(f, reach);
  list_ghost_images(f, reach);
  place_ghosts(f);
  refresh_ghosts(f);
}

void SweSolver::check_periodic_layout(const particles::FluidParticles& f, double reach) const {
  const bool px = periodic_.x, py = periodic_.y && p_.dim == 2;
  if (!px && !py) return;
  const auto& pb = periodic_;
  // One image per axis suffices only while the period covers the reach; beyond that a
  // particle would also need its images at +-2L.
  const auto check_period = [&](const char* axis, double length) {
    if (length >= reach) return;
    std::ostringstream m;
    m << "periodic " << axis << ": the period " << length
      << " m is shorter than the neighbour reach 2 " << p_.search_margin << " h_max = " << reach
      << " m (domain too small for the resolution)";
    throw InputError(m.str());
  };
  if (px) check_period("x", pb.length_x());
  if (py) check_period("y", pb.length_y());
  // Found in parallel; the first offender is named by a serial pass (no throw inside a
  // parallel region).
  bool outside = false;
#pragma omp parallel for if (n_fluid_ > kParallelMin) schedule(static) reduction(|| : outside)
  for (std::size_t i = 0; i < n_fluid_; ++i)
    outside = outside || (px && !(f.x[i] >= pb.x_lo && f.x[i] < pb.x_hi)) ||
              (py && !(f.y[i] >= pb.y_lo && f.y[i] < pb.y_hi));
  if (outside)
    for (std::size_t i = 0; i < n_fluid_; ++i) {
      if (px) check_inside("x", i, f.x[i], pb.x_lo, pb.x_hi);
      if (py) check_inside("y", i, f.y[i], pb.y_lo, pb.y_hi);
    }
}

void SweSolver::list_ghost_images(const particles::FluidParticles& f, double reach) {
  const bool px = periodic_.x, py = periodic_.y && p_.dim == 2;
  const auto& pb = periodic_;
  const auto images_of = [&](std::size_t i) {
    GhostImages im;
    im.nx = axis_images(f.x[i], walls_.x_min, walls_.x_max, px, pb.x_lo, pb.x_hi, reach, im.x);
    if (p_.dim == 2) im.ny = axis_images(f.y[i], walls_.y_min, walls_.y_max, py, pb.y_lo, pb.y_hi, reach, im.y);
    return im;
  };
  // Ghosts in particle order whatever the thread count: each thread takes one contiguous block
  // of particles, counts its ghosts, and fills them in after the blocks before it.
#pragma omp parallel if (n_fluid_ > kParallelMin)
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = n_fluid_ * t / threads, hi = n_fluid_ * (t + 1) / threads;
    std::size_t mine = 0;
    for (std::size_t i = lo; i < hi; ++i) mine += images_of(i).count();
#pragma omp single
    block_start_.assign(threads + 1, 0);
    block_start_[t + 1] = mine;
#pragma omp barrier
#pragma omp single
    {
      for (std::size_t b = 0; b < threads; ++b) block_start_[b + 1] += block_start_[b];
      const std::size_t total = block_start_[threads];
      ghost_source_.resize(total);
      ghost_ax_.resize(total);
      ghost_ay_.resize(total);
      ghost_sx_.resize(total);
      ghost_sy_.resize(total);
    }
    std::size_t k = block_start_[t];
    const auto add = [&](std::size_t i, double ax, double sx, double ay, double sy) {
      ghost_source_[k] = static_cast<std::uint32_t>(i);
      ghost_ax_[k] = ax;
      ghost_ay_[k] = ay;
      ghost_sx_[k] = static_cast<signed char>(sx);
      ghost_sy_[k] = static_cast<signed char>(sy);
      ++k;
    };
    for (std::size_t i = lo; i < hi; ++i) {
      const GhostImages im = images_of(i);
      for (int a = 0; a < im.nx; ++a) add(i, im.x[a].a, im.x[a].s, 0.0, 1.0);
      for (int b = 0; b < im.ny; ++b) add(i, 0.0, 1.0, im.y[b].a, im.y[b].s);
      for (int a = 0; a < im.nx; ++a)
        for (int b = 0; b < im.ny; ++b) add(i, im.x[a].a, im.x[a].s, im.y[b].a, im.y[b].s);
    }
  }
}

void SweSolver::place_ghosts(particles::FluidParticles& f) {
  const std::size_t total = ghost_source_.size();
  f.resize(n_fluid_ + total);
  row_source_.resize(f.size());
#pragma omp parallel for if (total > kParallelMin) schedule(static)
  for (std::size_t k = 0; k < total; ++k) {
    const std::size_t g = n_fluid_ + k, i = ghost_source_[k];
    f.x[g] = ghost_ax_[k] + ghost_sx_[k] * f.x[i];
    f.y[g] = ghost_ay_[k] + ghost_sy_[k] * f.y[i];
    f.mass[g] = f.mass[i];
    f.h0[g] = f.h0[i];
    f.rho0[g] = f.rho0[i];
    const bool mirrored = ghost_sx_[k] < 0 || ghost_sy_[k] < 0;
    row_source_[g] = mirrored ? -1 : static_cast<std::int32_t>(i);
  }
}

void SweSolver::generate_virtual_ghosts(const particles::FluidParticles& f) {
  vghost_offsets_.assign(n_fluid_ + 1, 0);
  vghosts_.clear();
  if (!virtual_walls_ || virtual_walls_->empty()) return;
  // The ghosts are made several times per step (at the predicted h, at the final h, with the
  // final velocities) at the same positions, and most particles have no wall in reach. Each
  // walk records how far the nearest virtual particle is at least; a later walk at the same
  // position whose reach stays inside that would find nothing and is skipped. The probe
  // reaches past 2 h by the search margin so that h growing in the density solve keeps the
  // record useful.
  constexpr double kNever = std::numeric_limits<double>::quiet_NaN();  // equal to no position
  wall_clearance_.resize(n_fluid_, {kNever, kNever, 0.0});
  // Blocks of particles walked side by side, each into a buffer of its own, then joined in
  // block order: the same ghosts in the same order for any thread count.
  constexpr std::size_t kBlock = 1024;
  const std::size_t blocks = (n_fluid_ + kBlock - 1) / kBlock;
  if (block_ghosts_.size() < blocks) block_ghosts_.resize(blocks);
#pragma omp parallel for schedule(dynamic, 1) if (n_fluid_ > kParallelMin)
  for (std::size_t b = 0; b < blocks; ++b) {
    boundaries::GhostBuffer& out = block_ghosts_[b];
    out.clear();
    for (std::size_t i = b * kBlock; i < std::min(n_fluid_, (b + 1) * kBlock); ++i) {
      WallClearance& c = wall_clearance_[i];
      const double reach = 2.0 * f.h[i];
      if (!(f.x[i] == c.x && f.y[i] == c.y && reach * reach <= c.r2)) {
        const boundaries::FluidPoint p{Vec2(f.x[i], f.y[i]), Vec2(f.u_full[i], f.v_full[i]), f.h[i],
                                       f.h0[i], f.mass[i]};
        c = {f.x[i], f.y[i], virtual_walls_->append_ghosts_probing(p, virtual_slip_, p_.search_margin * reach, out)};
      }
      vghost_offsets_[i + 1] = out.size();  // within the block, shifted below
    }
  }
  std::vector<std::size_t> start(blocks + 1, 0);
  for (std::size_t b = 0; b < blocks; ++b) start[b + 1] = start[b] + block_ghosts_[b].size();
  vghosts_.resize(start[blocks]);
#pragma omp parallel for schedule(static) if (n_fluid_ > kParallelMin)
  for (std::size_t b = 0; b < blocks; ++b) {
    block_ghosts_[b].copy_to(vghosts_, start[b]);
    for (std::size_t i = b * kBlock; i < std::min(n_fluid_, (b + 1) * kBlock); ++i) vghost_offsets_[i + 1] += start[b];
  }
}

void SweSolver::add_buffer_rows(particles::FluidParticles& f) {
  n_buffer_rows_ = 0;
  if (!buffer_zones_ || buffer_zones_->empty()) return;
  buffer_row_particle_.clear();
  buffer_zone_rows_.clear();
  for (const auto& z : *buffer_zones_) {
    const auto& b = z.particles();
    const std::size_t before = buffer_row_particle_.size();
    for (std::size_t o = 0; o < b.size(); ++o)
      if (b.active[o]) buffer_row_particle_.push_back(static_cast<std::uint32_t>(o));
    buffer_zone_rows_.push_back(buffer_row_particle_.size() - before);
  }
  n_buffer_rows_ = buffer_row_particle_.size();
  const std::size_t first = f.size();
  f.resize(first + n_buffer_rows_);
  row_source_.resize(f.size(), -1);
  std::size_t r = first;
  for (const auto& z : *buffer_zones_) {
    const auto& b = z.particles();
    for (std::size_t o = 0; o < b.size(); ++o) {
      if (!b.active[o]) continue;
      f.x[r] = b.x[o];
      f.y[r] = b.y[o];
      f.mass[r] = b.mass[o];
      f.h0[r] = f.h[r] = z.smoothing_length();
      // The bed under a buffer particle: the bed half a spacing inside the line, at the
      // particle's foot, continued outwards along its gradient - a line on the DEM's edge has
      // no bed behind it, and the bed fit near an edge is one-sided.
      f.bed[r] = 0.0;
      if (bed_ || line_) {
        const Vec2 p(b.x[o], b.y[o]);
        const auto& ob = z.boundary();
        const Vec2 foot = ob.global(0.5 * z.spacing(), std::clamp(ob.local(p).y(), 0.0, ob.length()));
        const terrain::BedSample s = bed_ ? bed_->sample(foot) : line_->sample(foot.x());
        if (s.inside()) f.bed[r] = s.elevation + s.gradient.dot(p - foot);
      }
      ++r;
    }
  }
  refresh_buffer_rows(f);
}

// The zones' current states into their rows: rho = rho_w d [formulation §4.2], Omega from the
// interior (see BufferParticles::omega).
void SweSolver::refresh_buffer_rows(particles::FluidParticles& f) {
  if (n_buffer_rows_ == 0) return;
  const std::size_t first = f.size() - n_buffer_rows_;
  std::size_t r = first;
  for (std::size_t k = 0; k < buffer_zones_->size(); ++k) {
    const auto& z = (*buffer_zones_)[k];
    const auto& b = z.particles();
    const Vec2 n = z.boundary().normal(), t = z.boundary().tangent();
    // The zone's rows are those add_buffer_rows gave its active particles then.
    for (const std::size_t end = r + buffer_zone_rows_[k]; r < end; ++r) {
      const std::size_t o = buffer_row_particle_[r - first];
      f.rho[r] = f.rho0[r] = kWaterDensity * b.depth[o];
      f.depth[r] = b.depth[o];
      f.omega[r] = b.omega[o];
      f.conc[r] = b.conc[o];
      const double u = b.u_n[o] * n.x() + b.u_t[o] * t.x();
      const double v = p_.dim == 2 ? b.u_n[o] * n.y() + b.u_t[o] * t.y() : 0.0;
      f.u[r] = f.u_full[r] = u;
      f.v[r] = f.v_full[r] = v;
    }
  }
}

void SweSolver::refresh_ghosts(particles::FluidParticles& f) {
  refresh_buffer_rows(f);
  const bool no_slip = walls_.slip == boundaries::WallSlip::kNoSlip;
  const std::size_t ghosts = ghost_source_.size();
#pragma omp parallel for if (ghosts > kParallelMin) schedule(static)
  for (std::size_t k = 0; k < ghosts; ++k) {
    // No slip reverses the whole velocity of a mirror image; a periodic translation is the
    // same water, so its velocity is copied unchanged (sx = sy = +1).
    const bool mirrored = ghost_sx_[k] < 0 || ghost_sy_[k] < 0;
    const std::size_t g = n_fluid_ + k, i = ghost_source_[k];
    f.rho[g] = f.rho[i];
    f.h[g] = f.h[i];
    f.omega[g] = f.omega[i];
    f.depth[g] = f.depth[i];
    f.conc[g] = f.conc[i];
    for (auto& c : f.species_conc) c[g] = c[i];
    f.bed[g] = f.bed[i];  // the bed is taken as mirror-symmetric about a wall, periodic across L
    const double sx = no_slip && mirrored ? -1.0 : ghost_sx_[k];
    const double sy = no_slip && mirrored ? -1.0 : ghost_sy_[k];
    f.u[g] = sx * f.u[i];
    f.v[g] = sy * f.v[i];
    f.u_full[g] = sx * f.u_full[i];
    f.v_full[g] = sy * f.v_full[i];
  }
}

}  // namespace sphflood::swe
