// SweSolver: wall ghosts, neighbour candidates, bed sampling, time-scale; the names of options.
#include "sphflood/swe/swe_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"

namespace sphflood::swe {

Stabilisation stabilisation_from_name(const std::string& name) {
  if (name == "lax_friedrichs") return Stabilisation::kLaxFriedrichs;
  if (name == "monaghan") return Stabilisation::kMonaghan;
  if (name == "none") return Stabilisation::kNone;
  throw InputError("swe.stabilisation must be \"lax_friedrichs\", \"monaghan\" or \"none\" (got \"" +
                   name + "\")");
}

std::string to_string(Stabilisation s) {
  switch (s) {
    case Stabilisation::kLaxFriedrichs: return "lax_friedrichs";
    case Stabilisation::kMonaghan: return "monaghan";
    case Stabilisation::kNone: return "none";
  }
  return "";
}

BedModel bed_model_from_name(const std::string& name) {
  if (name == "classical") return BedModel::kClassical;
  if (name == "bed_following") return BedModel::kBedFollowing;
  throw InputError("swe.bed_model must be \"classical\" or \"bed_following\" (got \"" + name + "\")");
}

PressureForm pressure_form_from_name(const std::string& name) {
  if (name == "variational") return PressureForm::kVariational;
  if (name == "balanced") return PressureForm::kBalanced;
  if (name == "auto") return PressureForm::kAuto;
  throw InputError("swe.pressure must be \"auto\", \"variational\" or \"balanced\" (got \"" +
                   name + "\")");
}

SweSolver::SweSolver(SweParameters parameters, boundaries::MirrorWalls walls,
                     const terrain::BedSampler* bed, const terrain::BedLine* line)
    : p_(parameters), walls_(walls), bed_(bed), line_(line) {
  if (p_.dim != 1 && p_.dim != 2) throw InputError("swe: dimension must be 1 or 2");
  if (p_.dim == 1 && bed_) throw InputError("swe: a 2-D bed sampler cannot drive a 1-D run");
  if (p_.dim == 2 && line_) throw InputError("swe: a 1-D bed line cannot drive a 2-D run");
  if (line_) flat_bed_ = line_->flat();
  // "No bed terms on a flat bed": a bed whose valid cells all have one elevation has zero
  // gradient and curvature everywhere, so those terms are skipped.
  if (bed_) {
    const auto& b = bed_->particles();
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int row = 0; row < b.height(); ++row)
      for (int col = 0; col < b.width(); ++col)
        if (b.valid(col, row)) {
          lo = std::min(lo, b.elevation(col, row));
          hi = std::max(hi, b.elevation(col, row));
        }
    flat_bed_ = !(hi > lo);
  }
  balanced_ = p_.pressure == PressureForm::kBalanced ||
              (p_.pressure == PressureForm::kAuto && !flat_bed_);
}

void SweSolver::strip_ghosts(particles::FluidParticles& f) {
  if (f.size() != n_fluid_ && n_fluid_ > 0) f.resize(n_fluid_);
  ghost_source_.clear();
  ghost_ax_.clear();
  ghost_ay_.clear();
  ghost_sx_.clear();
  ghost_sy_.clear();
}

void SweSolver::add_ghosts(particles::FluidParticles& f) {
  if (!walls_.any()) return;
  double h_max = 0.0;
  for (std::size_t i = 0; i < n_fluid_; ++i) h_max = std::max(h_max, f.h[i]);
  // A ghost matters to every fluid particle whose (or whose source's) support reaches it, so
  // the reach uses the largest h: 2 margin h_max from the wall.
  const double reach = 2.0 * p_.search_margin * h_max;
  const auto add = [&](std::uint32_t i, double ax, double sx, double ay, double sy) {
    ghost_source_.push_back(i);
    ghost_ax_.push_back(ax);
    ghost_ay_.push_back(ay);
    ghost_sx_.push_back(static_cast<signed char>(sx));
    ghost_sy_.push_back(static_cast<signed char>(sy));
  };
  for (std::size_t i = 0; i < n_fluid_; ++i) {
    const auto s = static_cast<std::uint32_t>(i);
    // Mirror across x walls (x' = 2 x_w - x), across y walls, and both near a corner.
    double mx[2] = {0, 0};
    int nx = 0;
    if (walls_.x_min == walls_.x_min && f.x[i] - walls_.x_min < reach) mx[nx++] = 2.0 * walls_.x_min;
    if (walls_.x_max == walls_.x_max && walls_.x_max - f.x[i] < reach) mx[nx++] = 2.0 * walls_.x_max;
    double my[2] = {0, 0};
    int ny = 0;
    if (p_.dim == 2) {
      if (walls_.y_min == walls_.y_min && f.y[i] - walls_.y_min < reach) my[ny++] = 2.0 * walls_.y_min;
      if (walls_.y_max == walls_.y_max && walls_.y_max - f.y[i] < reach) my[ny++] = 2.0 * walls_.y_max;
    }
    for (int a = 0; a < nx; ++a) add(s, mx[a], -1.0, 0.0, 1.0);
    for (int b = 0; b < ny; ++b) add(s, 0.0, 1.0, my[b], -1.0);
    for (int a = 0; a < nx; ++a)
      for (int b = 0; b < ny; ++b) add(s, mx[a], -1.0, my[b], -1.0);
  }
  f.resize(n_fluid_ + ghost_source_.size());
  for (std::size_t k = 0; k < ghost_source_.size(); ++k) {
    const std::size_t g = n_fluid_ + k, i = ghost_source_[k];
    f.x[g] = ghost_ax_[k] + ghost_sx_[k] * f.x[i];
    f.y[g] = ghost_ay_[k] + ghost_sy_[k] * f.y[i];
    f.mass[g] = f.mass[i];
    f.h0[g] = f.h0[i];
    f.rho0[g] = f.rho0[i];
  }
  refresh_ghosts(f);
}

void SweSolver::generate_virtual_ghosts(const particles::FluidParticles& f) {
  vghost_offsets_.assign(n_fluid_ + 1, 0);
  vghosts_.clear();
  if (!virtual_walls_ || virtual_walls_->empty()) return;
  for (std::size_t i = 0; i < n_fluid_; ++i) {
    const boundaries::FluidPoint p{Vec2(f.x[i], f.y[i]), Vec2(f.u_full[i], f.v_full[i]), f.h[i],
                                   f.h0[i], f.mass[i]};
    virtual_walls_->append_ghosts(p, virtual_slip_, vghosts_);
    vghost_offsets_[i + 1] = vghosts_.size();
  }
}

void SweSolver::refresh_ghosts(particles::FluidParticles& f) {
  const bool no_slip = walls_.slip == boundaries::WallSlip::kNoSlip;
  for (std::size_t k = 0; k < ghost_source_.size(); ++k) {
    const std::size_t g = n_fluid_ + k, i = ghost_source_[k];
    f.rho[g] = f.rho[i];
    f.h[g] = f.h[i];
    f.omega[g] = f.omega[i];
    f.depth[g] = f.depth[i];
    f.conc[g] = f.conc[i];
    f.bed[g] = f.bed[i];  // the bed is taken as mirror-symmetric about the wall
    const double sx = no_slip ? -1.0 : ghost_sx_[k], sy = no_slip ? -1.0 : ghost_sy_[k];
    f.u[g] = sx * f.u[i];
    f.v[g] = sy * f.v[i];
    f.u_full[g] = sx * f.u_full[i];
    f.v_full[g] = sy * f.v_full[i];
  }
}

void SweSolver::build_neighbours(const particles::FluidParticles& f) {
  const std::size_t n = f.size();
  search_h_.resize(n);
  for (std::size_t i = 0; i < n; ++i) search_h_[i] = p_.search_margin * f.h[i];
  grid_.build(f.x, p_.dim == 2 ? std::span<const double>(f.y) : std::span<const double>(),
              search_h_, p_.dim);
  list_.build(grid_, neighbors::NeighborCriterion::kSymmetric);
  // The lists are in particle order (original indices), so the pair loops read them directly.
  offsets_ = list_.offsets();
  pairs_ = list_.indices();
}

void SweSolver::prepare(particles::FluidParticles& f, bool reorder) {
  strip_ghosts(f);
  n_fluid_ = f.size();
  if (reorder && n_fluid_ > 1) {
    search_h_.assign(f.h.begin(), f.h.end());
    grid_.build(f.x, p_.dim == 2 ? std::span<const double>(f.y) : std::span<const double>(),
                search_h_, p_.dim);
    f.reorder(grid_.order(), scratch_);
  }
  add_ghosts(f);
  build_neighbours(f);
}

void SweSolver::predict_density(particles::FluidParticles& f, double dt) {
  const double d = p_.dim;
#pragma omp parallel for if (n_fluid_ > kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n_fluid_; ++i) {
    f.rho[i] *= 1.0 + dt * f.psi[i];
    f.h[i] *= 1.0 - dt * f.psi[i] / d;
  }
}

std::size_t SweSolver::sample_bed(particles::FluidParticles& f) {
  // Works before or after prepare(): the fluid rows are the ones that are not ghosts.
  const std::size_t n_fluid = f.size() - ghost_source_.size();
  outside_bed_.assign(n_fluid, 0);
  if (!bed_ && !line_) {
    for (std::size_t i = 0; i < n_fluid; ++i) {
      f.bed[i] = f.bed_dx[i] = f.bed_dy[i] = 0.0;
      f.bed_kxx[i] = f.bed_kxy[i] = f.bed_kyy[i] = 0.0;
    }
    return 0;
  }
  std::size_t outside = 0;
#pragma omp parallel for if (n_fluid > kParallelMin) schedule(static) reduction(+ : outside)
  for (std::size_t i = 0; i < n_fluid; ++i) {
    const terrain::BedSample s = bed_ ? bed_->sample(Vec2(f.x[i], f.y[i])) : line_->sample(f.x[i]);
    if (!s.inside()) {
      outside_bed_[i] = 1;
      ++outside;
      continue;
    }
    f.bed[i] = s.elevation;
    f.manning[i] = s.manning;
    f.bed_dx[i] = s.gradient.x();
    f.bed_dy[i] = s.gradient.y();
    f.bed_kxx[i] = s.curvature(0, 0);
    f.bed_kxy[i] = s.curvature(0, 1);
    f.bed_kyy[i] = s.curvature(1, 1);
  }
  return outside;
}

double SweSolver::cfl_time_scale(const particles::FluidParticles& f) const {
  const double hb = bed_    ? bed_->particles().smoothing_length()
                    : line_ ? line_->smoothing_length()
                            : std::numeric_limits<double>::infinity();
  double t = std::numeric_limits<double>::infinity();
#pragma omp parallel for if (n_fluid_ > kParallelMin) schedule(static) reduction(min : t)
  for (std::size_t i = 0; i < n_fluid_; ++i) {
    const double speed = std::hypot(f.u_full[i], f.v_full[i]) + std::sqrt(kGravity * f.depth[i]);
    if (speed > 0.0) t = std::min(t, std::min(f.h[i], hb) / speed);
  }
  return t;
}

}  // namespace sphflood::swe
