// FluidParticles: resizing, appending, reordering by cell and compaction of all arrays at once.
#include "sphflood/particles/fluid_particles.hpp"

#include <iterator>
#include <string_view>

namespace sphflood::particles {

namespace {

// Every fixed per-particle array with its checkpoint name, in declaration order: reorder,
// compaction, resizing and checkpoints go through this list (then the species arrays).
struct NamedArray {
  const char* name;
  std::vector<double> FluidParticles::*array;
};
constexpr NamedArray kArrays[] = {
    {"x", &FluidParticles::x},          {"y", &FluidParticles::y},
    {"u", &FluidParticles::u},          {"v", &FluidParticles::v},
    {"u_full", &FluidParticles::u_full}, {"v_full", &FluidParticles::v_full},
    {"ax", &FluidParticles::ax},        {"ay", &FluidParticles::ay},
    {"mass", &FluidParticles::mass},    {"rho", &FluidParticles::rho},
    {"h", &FluidParticles::h},          {"h0", &FluidParticles::h0},
    {"rho0", &FluidParticles::rho0},    {"omega", &FluidParticles::omega},
    {"depth", &FluidParticles::depth},  {"psi", &FluidParticles::psi},
    {"bed", &FluidParticles::bed},      {"manning", &FluidParticles::manning},
    {"bed_dx", &FluidParticles::bed_dx}, {"bed_dy", &FluidParticles::bed_dy},
    {"bed_kxx", &FluidParticles::bed_kxx}, {"bed_kxy", &FluidParticles::bed_kxy},
    {"bed_kyy", &FluidParticles::bed_kyy}, {"conc", &FluidParticles::conc}};

// No array and no name is listed twice.
constexpr bool listed_once() {
  for (std::size_t a = 0; a < std::size(kArrays); ++a)
    for (std::size_t b = a + 1; b < std::size(kArrays); ++b)
      if (kArrays[a].array == kArrays[b].array || std::string_view(kArrays[a].name) == kArrays[b].name) return false;
  return true;
}
static_assert(listed_once(), "FluidParticles: an array or a name is listed twice in kArrays");
// FluidParticles holds the listed arrays, the species arrays and their keys, and nothing else:
// a member added without its row here would be lost by reorder, compact and checkpoints.
static_assert(sizeof(FluidParticles) == std::size(kArrays) * sizeof(std::vector<double>) +
                                            sizeof(FluidParticles::species_conc) + sizeof(FluidParticles::species_keys),
              "FluidParticles has a member that kArrays (fluid_particles.cpp) does not list");

// Below this many particles a reordering runs on one thread (a team costs more than the copy).
constexpr std::size_t kParallelRows = 1024;

}  // namespace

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
  const std::size_t n = order.size();
  scratch.resize(n);
  const auto arrays = named_arrays();
  // Each array gathered by the whole team into the scratch, which one thread then swaps in.
#pragma omp parallel if (n > kParallelRows)
  for (const auto& entry : arrays) {
    std::vector<double>& a = *entry.second;
#pragma omp for schedule(static)
    for (std::size_t k = 0; k < n; ++k) scratch[k] = a[order[k]];
#pragma omp single
    {
      a.swap(scratch);
      scratch.resize(n);
    }
  }
}

void FluidParticles::compact(std::span<const std::uint8_t> keep) {
  // Most steps remove nothing: the arrays move only from the first particle that goes.
  const std::size_t n = size();
  std::size_t first = 0;
  while (first < n && keep[first]) ++first;
  if (first == n) return;
  for_each_array([&](std::vector<double>& a) {
    std::size_t out = first;
    for (std::size_t k = first; k < a.size(); ++k)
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
  std::vector<std::pair<const char*, std::vector<double>*>> arrays;
  arrays.reserve(std::size(kArrays) + species_conc.size());
  for (const auto& [name, array] : kArrays) arrays.emplace_back(name, &(this->*array));
  for (std::size_t s = 0; s < species_conc.size(); ++s) arrays.emplace_back(species_keys[s].c_str(), &species_conc[s]);
  return arrays;
}

}  // namespace sphflood::particles
