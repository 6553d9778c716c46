// FluidParticles: the water particles as a structure of arrays (SI units, local coordinates).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace sphflood::particles {

// Every per-particle quantity of formulation §1–§5, one array each. In 1-D, y and v stay 0.
// Positions are relative to the GeoReference origin. Velocities: `u, v` hold the leapfrog
// mid-step value v^{n-1/2} (advanced), `u_full, v_full` the full-step estimate v^n used by
// forces, friction and output.
struct FluidParticles {
  std::vector<double> x, y;            // m
  std::vector<double> u, v;            // m/s, v^{n-1/2}
  std::vector<double> u_full, v_full;  // m/s, v^n
  std::vector<double> ax, ay;          // m/s^2, acceleration without friction
  std::vector<double> mass;            // kg (fixed at creation)
  std::vector<double> rho;             // kg/m^2 (area density; line density in 1-D)
  std::vector<double> h;               // m, smoothing length
  std::vector<double> h0, rho0;        // reference h_i^0 and rho_i^0 of h = h0 (rho0/rho)^(1/d)
  std::vector<double> omega;           // Omega_i = alpha_i / (d rho_i), the grad-h term
  std::vector<double> depth;           // m, rho / rho_w
  std::vector<double> psi;             // 1/s, (1/rho) D rho / Dt (density predictor)
  std::vector<double> bed, manning;    // m, s m^-1/3 at the particle
  std::vector<double> bed_dx, bed_dy;  // grad b
  std::vector<double> bed_kxx, bed_kxy, bed_kyy;  // grad grad b, 1/m
  std::vector<double> conc;            // kg/m^3, pollutant concentration (species 0)
  // Species 1, 2, ... of a run with several pollutants, one array each, and their checkpoint
  // names ("conc_<species>"); both empty for one pollutant, which then costs nothing extra.
  std::vector<std::vector<double>> species_conc;
  std::vector<std::string> species_keys;

  std::size_t size() const { return x.size(); }
  std::size_t species_count() const { return 1 + species_conc.size(); }
  // The concentration array of species s (0: conc).
  std::vector<double>& concentration(std::size_t s) { return s == 0 ? conc : species_conc[s - 1]; }
  const std::vector<double>& concentration(std::size_t s) const { return s == 0 ? conc : species_conc[s - 1]; }
  // Adds the arrays of species 1, 2, ... named `keys`, sized like the others and zero.
  void add_species(const std::vector<std::string>& keys);

  void resize(std::size_t n);
  // Appends one particle at rest with the given mass, reference density and smoothing length.
  void add(double px, double py, double m, double rho_ref, double h_ref, double c = 0.0);
  // Reorders every array: new[k] = old[order[k]]. `scratch` is reused to avoid allocations.
  void reorder(std::span<const std::uint32_t> order, std::vector<double>& scratch);
  // Removes the particles with keep[i] == 0, preserving the order of the others.
  void compact(std::span<const std::uint8_t> keep);
  // Every per-particle array with its name, in declaration order (checkpoints).
  std::vector<std::pair<const char*, std::vector<double>*>> named_arrays();

 private:
  template <class F>
  void for_each_array(F&& f);
};

}  // namespace sphflood::particles
