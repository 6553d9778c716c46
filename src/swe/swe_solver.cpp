// SweSolver: neighbour candidates, density prediction, bed sampling, time-scale; the names of options.
#include "sphflood/swe/swe_solver.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"

namespace sphflood::swe {

RowSplit pair_loop_split(std::size_t rows) {
  return RowSplit(rows, rows > kParallelMin ? omp_get_max_threads() : 1, kRowsPerTask);
}

PairInputs SweSolver::pair_inputs(const particles::FluidParticles& f) const {
  return {f.x.data(),      f.y.data(),          f.h.data(),          inv_h_.data(),
          dw_scale_.data(), offsets_.data(),     pairs_.data(),       vghosts_.x.data(),
          vghosts_.y.data(), vghost_offsets_.data()};
}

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
  if (name == "blended") return PressureForm::kBlended;
  if (name == "auto") return PressureForm::kAuto;
  throw InputError("swe.pressure must be \"auto\", \"blended\", \"variational\" or \"balanced\" (got \"" +
                   name + "\")");
}

double blend_weight(double froude, double froude_full) {
  const double low = 0.25 * froude_full;
  if (!(froude > low)) return 0.0;
  if (froude >= froude_full) return 1.0;
  const double s = (froude - low) / (froude_full - low);
  return s * s * (3.0 - 2.0 * s);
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
  // On a flat bed the variational form has no bed term to mismatch: a still lake is a regular
  // lattice in equilibrium, so the blended form is the variational form there.
  blended_ = p_.pressure == PressureForm::kBlended && !flat_bed_;
  balanced_ = p_.pressure == PressureForm::kBalanced ||
              (p_.pressure == PressureForm::kAuto && !flat_bed_);
  if (blended_ && !(p_.blend_froude > 0.0))
    throw InputError("swe.blend_froude must be a positive Froude number (got " + std::to_string(p_.blend_froude) + ")");
}

void SweSolver::set_periodic(const boundaries::PeriodicBox& box) {
  box.validate();
  if (box.x && (walls_.x_min == walls_.x_min || walls_.x_max == walls_.x_max))
    throw InputError("x is both periodic and bounded by a wall: a periodic axis has no walls");
  if (box.y && (walls_.y_min == walls_.y_min || walls_.y_max == walls_.y_max))
    throw InputError("y is both periodic and bounded by a wall: a periodic axis has no walls");
  if (box.y && p_.dim == 1) throw InputError("periodic y in a 1-D run (only x exists there)");
  periodic_ = box;
}

namespace {

// margin h_i for every row: the smoothing lengths the neighbour grid is built on.
void margin_h(std::span<const double> h, double margin, std::vector<double>& out) {
  const std::size_t n = h.size();
  out.resize(n);
#pragma omp parallel for if (n > kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) out[i] = margin * h[i];
}

}  // namespace

void SweSolver::build_neighbours(const particles::FluidParticles& f) {
  margin_h(f.h, p_.search_margin, search_h_);
  grid_.build(f.x, p_.dim == 2 ? std::span<const double>(f.y) : std::span<const double>(),
              search_h_, p_.dim);
  list_.build(grid_, neighbors::NeighborCriterion::kSymmetric);
  // The lists are in particle order (original indices), so the pair loops read them directly.
  offsets_ = list_.offsets();
  pairs_ = list_.indices();
}

void SweSolver::prepare(particles::FluidParticles& f, bool reorder) {
  const PhaseTimer timer(times_.neighbours);
  strip_ghosts(f);
  support_pairs_.clear();  // the force pass finds them again for the new positions
  n_fluid_ = f.size();
  if (reorder && n_fluid_ > 1) {
    // Ordered on the grid that build_neighbours makes of the same rows (the same margin h, so
    // the same cells where there are no ghost rows): its scan then meets the particles in
    // ascending index and the neighbour rows come out sorted but for the particles that
    // changed cell since.
    margin_h(f.h, p_.search_margin, search_h_);
    grid_.build(f.x, p_.dim == 2 ? std::span<const double>(f.y) : std::span<const double>(),
                search_h_, p_.dim);
    f.reorder(grid_.order(), scratch_);
  }
  add_ghosts(f);
  add_buffer_rows(f);
  build_neighbours(f);
}

void SweSolver::predict_density(particles::FluidParticles& f, double dt) {
  const PhaseTimer timer(times_.density);
  const double d = p_.dim;
#pragma omp parallel for if (n_fluid_ > kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n_fluid_; ++i) {
    // The linear predictor is only good for small dt psi; a particle being crushed or torn at a
    // front (dt psi ~ -1) would get rho <= 0 and a NaN h. Beyond +-50 % per step the factors
    // are capped; the Newton-Raphson solve that follows finds the actual density.
    const double grow = std::clamp(1.0 + dt * f.psi[i], 0.5, 1.5);
    const double shrink = std::clamp(1.0 - dt * f.psi[i] / d, 0.5, 1.5);
    f.rho[i] *= grow;
    f.h[i] *= shrink;
  }
}

std::size_t SweSolver::sample_bed(particles::FluidParticles& f) {
  // Works before or after prepare(): the fluid rows are the ones that are not ghosts.
  const std::size_t n_fluid = f.size() - ghost_source_.size() - n_buffer_rows_;
  outside_bed_.resize(n_fluid);  // every entry is written below
  if (!bed_ && !line_) {
#pragma omp parallel for if (n_fluid > kParallelMin) schedule(static)
    for (std::size_t i = 0; i < n_fluid; ++i) {
      outside_bed_[i] = 0;
      f.bed[i] = f.bed_dx[i] = f.bed_dy[i] = 0.0;
      f.bed_kxx[i] = f.bed_kxy[i] = f.bed_kyy[i] = 0.0;
    }
    return 0;
  }
  std::size_t outside = 0;
#pragma omp parallel for if (n_fluid > kParallelMin) schedule(static) reduction(+ : outside)
  for (std::size_t i = 0; i < n_fluid; ++i) {
    const terrain::BedSample s = bed_ ? bed_->sample(Vec2(f.x[i], f.y[i])) : line_->sample(f.x[i]);
    outside_bed_[i] = s.inside() ? 0 : 1;
    if (!s.inside()) {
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

std::size_t SweSolver::cfl_limiting_particle(const particles::FluidParticles& f) const {
  const double hb = bed_    ? bed_->particles().smoothing_length()
                    : line_ ? line_->smoothing_length()
                            : std::numeric_limits<double>::infinity();
  std::size_t best = 0;
  double t = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n_fluid_; ++i) {
    const double speed = std::hypot(f.u_full[i], f.v_full[i]) + std::sqrt(kGravity * f.depth[i]);
    if (speed > 0.0 && std::min(f.h[i], hb) / speed < t) t = std::min(f.h[i], hb) / speed, best = i;
  }
  return best;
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
