// First-order decay of the pollutant species and the ingrowth of their daughters, integrated
// exactly over a step (C <- C exp(-k dt); a daughter by the two-member Bateman solution).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::transport {

// One pollutant species of the run. Species 0 is FluidParticles::conc, species s >= 1 its
// species_conc[s - 1]. A daughter comes later in the list than its parent (the scene reader
// checks it), so a chain has no cycle.
struct Species {
  std::string name = "pollutant";
  std::string unit = "kg/m3";
  double decay_rate = 0.0;  // 1/s, k at the run's water temperature; 0: conservative
  int daughter = -1;        // index of the species its decay forms, -1 for none
  double yield = 0.0;       // kg of daughter formed per kg of this species decayed
};

// k(T) = k20 theta^(T - 20): the Arrhenius-type temperature correction of a rate given at
// 20 degC [Chapra 1997, Surface Water-Quality Modeling, eq. 2.44].
double arrhenius_rate(double k20, double theta, double temperature_c);

// The fraction of C that one step of exact first-order decay removes: 1 - exp(-k dt), formed
// by expm1 so that it stays accurate for k dt << 1.
double decay_fraction(double k, double dt);

// C after exact first-order decay over dt: C exp(-k dt) = C (1 - decay_fraction), >= 0 for C >= 0.
double decay_step(double c, double k, double dt);

// The daughter concentration formed over dt by a parent that starts at c_parent, from the
// two-member Bateman solution [Bateman 1910, Proc. Cambridge Phil. Soc. 15: 423]:
//   D(dt) - D(0) exp(-k_d dt) = y c_p k_p (exp(-k_p dt) - exp(-k_d dt)) / (k_d - k_p),
// written as y c_p k_p exp(-min(k_p, k_d) dt) (1 - exp(-|k_d - k_p| dt)) / |k_d - k_p| (dt when
// k_d = k_p), which neither cancels nor overflows. Never negative.
double bateman_step(double c_parent, double k_parent, double k_daughter, double yield, double dt);

// What one decay step did to each species: kg lost by its own decay and kg formed from its
// parents (sum over the fluid particles of m_i / rho_w times the change).
struct DecayStep {
  std::vector<double> decayed, produced;
};

// True when some species decays: otherwise decay_species does nothing and the run does no work.
bool any_decay(const std::vector<Species>& species);

// Exact decay and ingrowth over dt on the fluid particles [0, n): every species s becomes
// C_s exp(-k_s dt) + sum over its parents p of bateman_step(C_p, ...), all from the values at the
// start of the step (species are updated from the last to the first, so a daughter is updated
// before its parent changes). `out` is resized to the species count and overwritten.
void decay_species(particles::FluidParticles& f, std::size_t n, const std::vector<Species>& species, double dt,
                   DecayStep& out);

}  // namespace sphflood::transport
