// Benchmark scenes and the timed step loop behind `sphflood bench` and the micro-benchmarks.
#pragma once

#include <cstddef>
#include <string>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::bench {

// The pollutant work of the synthetic dam break.
enum class Transport {
  kNone,       // "none": hydrodynamics only (no diffusion work at all)
  kIsotropic,  // "isotropic": constant isotropic D (DamBreakOptions::diffusivity)
  kElder,      // "elder": Elder's flow-aligned tensor from the Manning shear velocity
};
Transport transport_from_name(const std::string& name);  // throws InputError
std::string to_string(Transport t);

struct DamBreakOptions {
  std::size_t particles = 100000;  // fluid particles asked for (the reservoir is n x n, n = round(sqrt))
  double spacing = 1.0;            // m, particle spacing dx (h0 = 1.2 dx)
  double depth = 1.0;              // m, initial depth in the reservoir
  double manning = 0.01;           // s m^-1/3 (the Elder model needs a bed shear)
  Transport transport = Transport::kNone;
  double diffusivity = 0.1;        // m^2/s, the isotropic D
  // The pollutant: a step (C = 1 in the half of the reservoir next to the dam, 0 elsewhere: most
  // of the water stays uniform, as in a forecast) or a ramp (C = x / (n dx): no two particles
  // alike, so every particle takes the whole flux-corrected sub-step).
  bool ramp = false;
};

// A square reservoir of n x n particles at rest in the lower-left half of a dry, flat, walled
// basin twice its size (2 n dx by n dx), released at t = 0; the solver settings are the scene
// defaults of `sphflood run` (scene::simulation_config). The pollutant (C = 1 kg/m^3) fills the
// half of the reservoir next to the dam, so that diffusion has a front to work on (or, with
// `ramp`, rises across the whole reservoir).
struct DamBreak {
  particles::FluidParticles particles;
  integrate::SimulationConfig config;
};
DamBreak make_dam_break(const DamBreakOptions& options);

// Resident memory of the process (bytes): now (/proc/self/statm) and the peak so far
// (getrusage ru_maxrss).
std::size_t resident_bytes();
std::size_t peak_resident_bytes();
double process_cpu_seconds();  // user + system, all threads (getrusage)

// Shares of the loop's wall time by phase (integrate::PhaseTimes / wall seconds).
struct PhaseShares {
  double neighbours = 0.0, density = 0.0, forces = 0.0, transport = 0.0, bookkeeping = 0.0;
  double sum() const { return neighbours + density + forces + transport + bookkeeping; }
};

struct StepTiming {
  std::size_t particles = 0;  // fluid particles at the end of the timed steps
  long steps = 0;
  double wall_s = 0.0;
  double particle_steps_per_s = 0.0;  // sum over the timed steps of the fluid count, / wall_s
  // CPU seconds of the process over the same steps (all threads) and the rate per CPU second:
  // on a shared machine the wall time also counts the time other processes held the cores.
  double cpu_s = 0.0;
  double particle_steps_per_cpu_s = 0.0;
  double load_average = 0.0;  // 1-minute load average at the end (getloadavg)
  PhaseShares shares;
  // Flux-corrected diffusion over the timed steps: the share of particle sub-steps the limiter
  // skipped as quiet (0 without such sub-steps).
  double quiet_share = 0.0;
};

// Runs `warmup` steps untimed, then `steps` timed steps of `sim` (each as one
// Simulation::advance_step), with the phase timers reset in between.
StepTiming time_steps(integrate::Simulation& sim, long warmup, long steps);

// Steps `sim` from its start to `duration` as `sphflood run` does (each step ends at the next
// multiple of `every` at the latest), timed as time_steps times its steps: the solver alone
// over the same trajectory as the whole run, so that the two rates compare like for like.
StepTiming time_run_steps(integrate::Simulation& sim, double duration, double every);

}  // namespace sphflood::bench
