// Particle removal with its tally by reason, mass and pollutant.
#include "sphflood/integrate/particle_removal.hpp"

#include <utility>

#include "sphflood/core/types.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::integrate {

namespace {
const std::string kPrefix = "simulation/removal/";
}

ParticleRemoval::ParticleRemoval(DomainBox box, double h_removal_factor, int dim, std::vector<std::string> species)
    : box_(box), h_factor_(h_removal_factor), dim_(dim), species_(std::move(species)), species_removed_(species_.size(), 0.0) {}

bool ParticleRemoval::outside(const particles::FluidParticles& f, std::size_t i) const {
  return f.x[i] < box_.x_lo || f.x[i] > box_.x_hi || (dim_ == 2 && (f.y[i] < box_.y_lo || f.y[i] > box_.y_hi));
}

void ParticleRemoval::apply(particles::FluidParticles& f, const std::vector<std::uint8_t>& outside_bed) {
  const std::size_t n = f.size();
  keep_.resize(n);
  const auto too_big = [&](std::size_t i) { return f.h[i] > h_factor_ * f.h0[i]; };
  // The flags in parallel; the tallies (sums in particle order, so the same for any thread
  // count) only over the few particles that go, and only in a step where some do.
  bool any = false;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static) reduction(|| : any)
  for (std::size_t i = 0; i < n; ++i) {
    const bool go = outside(f, i) || too_big(i) || outside_bed[i] != 0;
    keep_[i] = go ? 0 : 1;
    any = any || go;
  }
  if (!any) return;
  for (std::size_t i = 0; i < n; ++i) {
    if (keep_[i]) continue;
    removed_.mass += f.mass[i];
    removed_.pollutant += f.mass[i] / kWaterDensity * f.conc[i];
    for (std::size_t s = 1; s <= species_removed_.size(); ++s)
      species_removed_[s - 1] += f.mass[i] / kWaterDensity * f.species_conc[s - 1][i];
    if (outside(f, i)) ++removed_.outside_domain;
    else if (outside_bed[i] != 0) ++removed_.outside_bed;
    else ++removed_.h_too_large;
  }
  f.compact(keep_);
}

void ParticleRemoval::save(StateRecord& r) const {
  r.integers[kPrefix + "outside_domain"] = {static_cast<std::int64_t>(removed_.outside_domain)};
  r.integers[kPrefix + "outside_bed"] = {static_cast<std::int64_t>(removed_.outside_bed)};
  r.integers[kPrefix + "h_too_large"] = {static_cast<std::int64_t>(removed_.h_too_large)};
  r.scalars[kPrefix + "mass"] = removed_.mass;
  r.scalars[kPrefix + "pollutant"] = removed_.pollutant;
  for (std::size_t k = 0; k < species_.size(); ++k) r.scalars[kPrefix + "species/" + species_[k]] = species_removed_[k];
}

void ParticleRemoval::restore(const StateRecord& r) {
  removed_.outside_domain = static_cast<std::size_t>(r.integer(kPrefix + "outside_domain"));
  removed_.outside_bed = static_cast<std::size_t>(r.integer(kPrefix + "outside_bed"));
  removed_.h_too_large = static_cast<std::size_t>(r.integer(kPrefix + "h_too_large"));
  removed_.mass = r.scalar(kPrefix + "mass");
  removed_.pollutant = r.scalar(kPrefix + "pollutant");
  for (std::size_t k = 0; k < species_.size(); ++k) species_removed_[k] = r.scalar(kPrefix + "species/" + species_[k]);
}

}  // namespace sphflood::integrate
