// Shared pieces of the validation case drivers (private to src/verify/cases).
#pragma once

#include <chrono>
#include <limits>
#include <string>
#include <vector>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/terrain/dem.hpp"
#include "sphflood/verify/thacker.hpp"
#include "sphflood/verify/cases.hpp"
#include "sphflood/verify/error_norms.hpp"

namespace sphflood::verify::detail {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Wall-clock seconds since construction.
class Stopwatch {
 public:
  double seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

// Collects a case's targets at one spacing: each check adds its target to the record's
// tolerance text and, when missed, a line to its failures. A NaN value misses every target.
class Checks {
 public:
  explicit Checks(CaseRecord& record) : record_(record) {}
  Checks(const Checks&) = delete;
  Checks& operator=(const Checks&) = delete;

  void at_most(const std::string& what, double value, double bound);
  void below(const std::string& what, double value, double bound);  // strictly
  void at_least(const std::string& what, double value, double bound);
  void above(const std::string& what, double value, double bound);  // strictly
  void near(const std::string& what, double value, double target, double tolerance);
  void equal(const std::string& what, double value, double target);
  void holds(const std::string& what, bool condition);
  // Writes the targets into the record's tolerance and sets passed; call once, last.
  void finish();

 private:
  void add(const std::string& target, bool ok, const std::string& measured);
  CaseRecord& record_;
  std::vector<std::string> targets_;
};

// A record with the case's identity filled in and every optional field NaN.
CaseRecord make_record(const std::string& name, int dimension, const std::string& field, double spacing);
// The record's E1, E2 and Einf from one set of norms.
inline void set_norms(CaseRecord& rec, const ErrorNorms& n) {
  rec.e1 = n.e1;
  rec.e2 = n.e2;
  rec.einf = n.einf;
}

// A cylindrical dam break [formulation §9.5]: 10 m of water inside r < radius, 1 m outside, on
// a square lattice of spacing dx filling the walled box [-half, half]^2 (masses from the lattice
// sum, h = 1.2 dx), flat frictionless bed, masses not calibrated (the initial step as sharp as
// the lattice allows).
struct Setup {
  particles::FluidParticles particles;
  integrate::SimulationConfig config;
};
Setup cylindrical_dam_break(double half, double radius, double dx);

// Thacker's planar oscillation as thacker-2d and envelope-thacker-2d start it: the paraboloid
// bed on a square DEM of spacing dx over the exact solution's length, and one particle per wet
// cell (depth above 1e-4 h0) with the exact depth and velocity at t = 0, h = 1.2 dx.
terrain::Dem thacker_dem(const ThackerPlanar& exact, double dx);
particles::FluidParticles thacker_particles(const ThackerPlanar& exact, const terrain::Dem& dem, double dx);

// The 1-D box source of formulation §9.1 as the box-1d cases run it: u = 2 m/s, depth 1 m, flat
// frictionless bed, periodic domain [0, kBoxL), C = 1 on [kBoxA, kBoxB]; the exact periodic
// solution (erf solution summed over images), the particles at spacing dx and the config with
// constant isotropic D (CFL 0.4).
constexpr double kBoxL = 4000.0, kBoxA = 1000.0, kBoxB = 2000.0, kBoxU = 2.0;
double box_exact(double x, double t, double D);
particles::FluidParticles box_particles(double dx);
integrate::SimulationConfig box_config(double D);
integrate::Simulation box_simulation(double D, double dx);

// %g-style short text of a number for messages.
std::string num(double value);

// The registries of the case files, appended in order by cases().
void add_dam_break_cases(std::vector<CaseInfo>& out);
void add_still_water_cases(std::vector<CaseInfo>& out);
void add_thacker_cases(std::vector<CaseInfo>& out);
void add_transport_cases(std::vector<CaseInfo>& out);
void add_open_boundary_cases(std::vector<CaseInfo>& out);
void add_wall_cases(std::vector<CaseInfo>& out);
void add_splitting_cases(std::vector<CaseInfo>& out);
void add_decay_cases(std::vector<CaseInfo>& out);

}  // namespace sphflood::verify::detail
