// FluidParticles: resizing, appending, reordering by cell and compaction of all arrays at once.
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::particles {

template <class F>
void FluidParticles::for_each_array(F&& f) {
  for (auto& [name, a] : named_arrays()) f(*a);
}

void FluidParticles::resize(std::size_t n) {
  for_each_array([n](std::vector<double>& a) { a.resize(n, 0.0); });
}

void FluidParticles::add(double px, double py, double m, double rho_ref, double h_ref, double c) {
  const std::size_t i = size();
  resize(i + 1);
  x[i] = px;
  y[i] = py;
  mass[i] = m;
  rho[i] = rho0[i] = rho_ref;
  h[i] = h0[i] = h_ref;
  omega[i] = 1.0;
  conc[i] = c;
}

void FluidParticles::reorder(std::span<const std::uint32_t> order, std::vector<double>& scratch) {
  scratch.resize(order.size());
  for_each_array([&](std::vector<double>& a) {
    for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = a[order[k]];
    a.swap(scratch);
    scratch.resize(order.size());
  });
}

void FluidParticles::compact(std::span<const std::uint8_t> keep) {
  for_each_array([&](std::vector<double>& a) {
    std::size_t out = 0;
    for (std::size_t k = 0; k < a.size(); ++k)
      if (keep[k]) a[out++] = a[k];
    a.resize(out);
  });
}

void FluidParticles::add_species(const std::vector<std::string>& keys) {
  for (const auto& key : keys) {
    species_keys.push_back(key);
    species_conc.emplace_back(size(), 0.0);
  }
}

std::vector<std::pair<const char*, std::vector<double>*>> FluidParticles::named_arrays() {
  std::vector<std::pair<const char*, std::vector<double>*>> arrays{{"x", &x},         {"y", &y},           {"u", &u},           {"v", &v},
          {"u_full", &u_full}, {"v_full", &v_full}, {"ax", &ax},         {"ay", &ay},
          {"mass", &mass},   {"rho", &rho},       {"h", &h},           {"h0", &h0},
          {"rho0", &rho0},   {"omega", &omega},   {"depth", &depth},   {"psi", &psi},
          {"bed", &bed},     {"manning", &manning}, {"bed_dx", &bed_dx}, {"bed_dy", &bed_dy},
          {"bed_kxx", &bed_kxx}, {"bed_kxy", &bed_kxy}, {"bed_kyy", &bed_kyy}, {"conc", &conc}};
  for (std::size_t s = 0; s < species_conc.size(); ++s) arrays.emplace_back(species_keys[s].c_str(), &species_conc[s]);
  return arrays;
}

}  // namespace sphflood::particles
