// The spills through a run: release, what is still to come, checkpoint.
#include "sphflood/integrate/spill_operator.hpp"

#include <algorithm>
#include <limits>
#include <string>

#include "sphflood/core/error.hpp"

namespace sphflood::integrate {

namespace {
std::string spill_prefix(std::size_t k) { return "simulation/spills/" + std::to_string(k) + "/"; }
}  // namespace

bool SpillOperator::release(particles::FluidParticles& f, double t, bool settle, std::optional<double> manning) {
  if (spills_.empty()) return false;
  const std::size_t before = f.size();
  bool changed = false;
  for (auto& s : spills_) changed = s.release_until(f, t, settle) || changed;
  if (manning)
    for (std::size_t i = before; i < f.size(); ++i) f.manning[i] = *manning;
  return changed;
}

bool SpillOperator::pending(double t) const {
  return std::any_of(spills_.begin(), spills_.end(),
                     [t](const boundaries::Spill& s) { return t < s.release().end() || !s.settled(t); });
}

bool SpillOperator::releases_later() const {
  return std::any_of(spills_.begin(), spills_.end(), [](const boundaries::Spill& s) { return s.release().end() > 0.0; });
}

double SpillOperator::largest_smoothing_length() const {
  double h = 0.0;
  for (const auto& s : spills_) h = std::max(h, s.smoothing_length());
  return h;
}

double SpillOperator::largest_particle_area() const {
  double area = 0.0;
  for (const auto& s : spills_) area = std::max(area, s.particle_area());
  return area;
}

double SpillOperator::pollutant_in() const {
  double kg = 0.0;
  for (const auto& s : spills_) kg += s.ledger().pollutant_in;
  return kg;
}

double SpillOperator::cfl_time_scale(double t) const {
  double scale = std::numeric_limits<double>::infinity();
  for (const auto& s : spills_) scale = std::min(scale, s.cfl_time_scale(t));
  return scale;
}

void SpillOperator::save(StateRecord& r) const {
  for (std::size_t k = 0; k < spills_.size(); ++k) spills_[k].save(r, spill_prefix(k));
}

void SpillOperator::restore(const StateRecord& r) {
  for (std::size_t k = 0; k < spills_.size(); ++k) spills_[k].restore(r, spill_prefix(k));
  if (r.scalars.contains(spill_prefix(spills_.size()) + "volume_in"))
    throw InputError("checkpoint: it has more spills than this run");
}

}  // namespace sphflood::integrate
