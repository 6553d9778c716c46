// First-order decay and Bateman ingrowth of the pollutant species, exact over a step.
#include "sphflood/transport/decay.hpp"

#include <algorithm>
#include <cmath>

#include "sphflood/core/types.hpp"

namespace sphflood::transport {

double arrhenius_rate(double k20, double theta, double temperature_c) {
  return k20 * std::pow(theta, temperature_c - 20.0);
}

double decay_fraction(double k, double dt) { return -std::expm1(-k * dt); }

double decay_step(double c, double k, double dt) { return c - c * decay_fraction(k, dt); }

double bateman_step(double c_parent, double k_parent, double k_daughter, double yield, double dt) {
  const double gap = std::abs(k_daughter - k_parent);
  // (1 - exp(-gap dt)) / gap, the time the ingrowth has to act; dt in the degenerate case.
  const double window = gap > 0.0 ? decay_fraction(gap, dt) / gap : dt;
  return yield * c_parent * k_parent * std::exp(-std::min(k_parent, k_daughter) * dt) * window;
}

bool any_decay(const std::vector<Species>& species) {
  return std::any_of(species.begin(), species.end(), [](const Species& s) { return s.decay_rate > 0.0; });
}

void decay_species(particles::FluidParticles& f, std::size_t n, const std::vector<Species>& species, double dt,
                   DecayStep& out) {
  const std::size_t count = species.size();
  out.decayed.assign(count, 0.0);
  out.produced.assign(count, 0.0);
  for (std::size_t s = count; s-- > 0;) {
    const Species& sp = species[s];
    std::vector<double>& c = f.concentration(s);
    const double q = decay_fraction(sp.decay_rate, dt);
    std::vector<std::size_t> parents;
    for (std::size_t p = 0; p < s; ++p)
      if (species[p].daughter == static_cast<int>(s)) parents.push_back(p);
    double lost = 0.0, formed = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double volume = f.mass[i] / kWaterDensity;
      const double own = c[i] * q;
      double grown = 0.0;
      // Parents come before s and still hold their values at the start of the step.
      for (const std::size_t p : parents)
        grown += bateman_step(f.concentration(p)[i], species[p].decay_rate, sp.decay_rate, species[p].yield, dt);
      c[i] = c[i] - own + grown;
      lost += volume * own;
      formed += volume * grown;
    }
    out.decayed[s] = lost;
    out.produced[s] = formed;
  }
}

}  // namespace sphflood::transport
