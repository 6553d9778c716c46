// The open boundaries' buffer zones through a run: start, motion, exchange, states, checkpoint.
#include "sphflood/integrate/open_boundary_operator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"

namespace sphflood::integrate {

namespace {
const std::string kPrefix = "simulation/open_boundaries/";
std::string zone_prefix(std::size_t k) { return kPrefix + std::to_string(k) + "/"; }
}  // namespace

OpenBoundaryOperator::OpenBoundaryOperator(std::vector<boundaries::OpenBoundary> lines,
                                           boundaries::SubcriticalInvariant invariant, double kappa, int dim,
                                           std::vector<std::string> species)
    : lines_(std::move(lines)),
      invariant_(invariant),
      kappa_(kappa),
      dim_(dim),
      species_(std::move(species)),
      species_out_(species_.size(), 0.0) {}

bool OpenBoundaryOperator::free_outflow_only() const {
  return std::all_of(zones_->begin(), zones_->end(), [](const auto& z) { return z.boundary().free_outflow(); });
}

void OpenBoundaryOperator::start(const particles::FluidParticles& f, double spacing) {
  if (empty()) return;
  std::vector<double> h0(f.h0.begin(), f.h0.end());
  if (!h0.empty()) std::nth_element(h0.begin(), h0.begin() + static_cast<std::ptrdiff_t>(h0.size() / 2), h0.end());
  spacing_ = spacing > 0.0 ? spacing : h0[h0.size() / 2] / kappa_;
  double depth = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) depth += f.rho0[i] / kWaterDensity / static_cast<double>(f.size());
  for (const auto& b : lines_) {
    b.validate(0.0, 0.0);
    const LineStart start = initial_line_depth(f, b, kappa_ * spacing_, depth);
    zones_->emplace_back(b, spacing_, kappa_, dim_, 0.0, start.depth, start.wet);
  }
}

// The interior depth a line starts from where it imposes none: the mean depth of the water
// within 2 h of it; on a dry line the depth at which the imposed inflow is critical (Fr = 1:
// d = (q^2/g)^(1/3) for a discharge, u^2/g for a velocity); else `fallback`.
OpenBoundaryOperator::LineStart OpenBoundaryOperator::initial_line_depth(const particles::FluidParticles& f,
                                                                         const boundaries::OpenBoundary& b, double h,
                                                                         double fallback) const {
  double sum = 0.0;
  std::size_t count = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec2 l = b.local(Vec2(f.x[i], f.y[i]));
    const bool along = dim_ == 1 || (l.y() >= 0.0 && l.y() <= b.length());
    if (along && std::abs(l.x()) <= 2.0 * h) {
      sum += f.rho0[i] / kWaterDensity;
      ++count;
    }
  }
  if (count > 0) return {sum / static_cast<double>(count), true};
  const auto bc = b.imposed(0.0);
  if (std::isfinite(bc.unit_discharge) && bc.unit_discharge > 0.0)
    return {std::cbrt(bc.unit_discharge * bc.unit_discharge / kGravity), false};
  if (std::isfinite(bc.velocity) && bc.velocity > 0.0) return {bc.velocity * bc.velocity / kGravity, false};
  return {fallback, false};
}

void OpenBoundaryOperator::check_data_until(double t, double t_end) {
  if (empty() || t_end <= covered_until_) return;
  for (const auto& z : *zones_) z.boundary().validate(t, t_end);
  covered_until_ = t_end;
}

void OpenBoundaryOperator::move(double dt) {
  for (auto& z : *zones_) z.move(dt);
}

void OpenBoundaryOperator::exchange(particles::FluidParticles& f, std::optional<double> manning) {
  const std::size_t n = f.size();
  keep_.assign(n, 1);
  for (auto& z : *zones_) z.exchange(f, keep_.size(), keep_);
  // The zones count species 0 of what they took; the other species leave with it.
  for (std::size_t i = 0; i < n && !species_out_.empty(); ++i)
    if (!keep_[i])
      for (std::size_t s = 1; s <= species_out_.size(); ++s)
        species_out_[s - 1] += f.mass[i] / kWaterDensity * f.species_conc[s - 1][i];
  if (manning)
    for (std::size_t i = n; i < f.size(); ++i) f.manning[i] = *manning;
  f.compact(keep_);
}

void OpenBoundaryOperator::update_states(const particles::FluidParticles& f, std::size_t n_fluid, double t) {
  for (auto& z : *zones_) z.update_states(f, n_fluid, t, invariant_);
}

double OpenBoundaryOperator::cfl_time_scale() const {
  double scale = std::numeric_limits<double>::infinity();
  for (const auto& z : *zones_) scale = std::min(scale, z.cfl_time_scale());
  return scale;
}

void OpenBoundaryOperator::save(StateRecord& r) const {
  if (empty()) return;
  r.scalars[kPrefix + "spacing"] = spacing_;
  for (std::size_t k = 0; k < zones_->size(); ++k) (*zones_)[k].save(r, zone_prefix(k));
  for (std::size_t k = 0; k < species_.size(); ++k) r.scalars[kPrefix + "species_out/" + species_[k]] = species_out_[k];
}

void OpenBoundaryOperator::restore(const StateRecord& r) {
  const bool recorded = r.scalars.contains(kPrefix + "spacing");
  if (empty()) {
    if (recorded) throw InputError("checkpoint: it was written with open boundaries, but this run has none");
    return;
  }
  if (!recorded) throw InputError("checkpoint: it was written without open boundaries, but this run has some");
  spacing_ = r.scalar(kPrefix + "spacing");
  for (std::size_t k = 0; k < lines_.size(); ++k) {
    zones_->emplace_back(lines_[k], spacing_, kappa_, dim_, 0.0, 0.0);
    zones_->back().restore(r, zone_prefix(k));
  }
  if (r.arrays.contains(zone_prefix(zones_->size()) + "x"))
    throw InputError("checkpoint: it has more open boundaries than this run");
  for (std::size_t k = 0; k < species_.size(); ++k) species_out_[k] = r.scalar(kPrefix + "species_out/" + species_[k]);
}

}  // namespace sphflood::integrate
