// The stability watch: each step's state checked, a failure stopped with its particle and term.
#pragma once

#include <cstddef>
#include <limits>

#include "sphflood/core/state_record.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::integrate {

// The closed-domain energy-head bound: the largest energy head b + d + |v|^2 / 2g of the initial
// water and the allowance above it (head NaN where the bound does not apply).
struct HeadBound {
  double head = std::numeric_limits<double>::quiet_NaN();  // m
  double slack = 0.0;                                       // m
};

// Where the watch stands in the run, for its messages.
struct StepPlace {
  double t;    // s
  long steps;  // steps taken
};

class StabilityWatch {
 public:
  // Sets the head bound from the initial fluid rows [0, n): in a closed domain (`closed`: no
  // periodic axis, no water that can enter with more head) H0 and 25 % of the deepest water.
  void start(const particles::FluidParticles& f, std::size_t n, bool closed);

  // Whether dt is still at least 1e-4 of the initial step.
  static bool time_step_holds(double dt, double dt_initial) { return dt >= 1e-4 * dt_initial; }
  // Throws the NumericalError of a collapsed step: the particle `limiting` that sets it and the
  // part of h / (|v| + sqrt(g d)) that collapsed.
  [[noreturn]] void time_step_collapsed(double dt, double dt_initial, const particles::FluidParticles& f,
                                        std::size_t limiting, StepPlace at) const;
  // Throws NumericalError at the first fluid particle (by index, the same for any thread count)
  // with a non-finite or negative quantity, naming the term of the step that broke it.
  void check_state(const particles::FluidParticles& f, std::size_t n, StepPlace at) const;
  // Throws NumericalError when water stands above the head bound (see the definition), with
  // the particle and a hint at splitting when `refining`.
  void check_head(const particles::FluidParticles& f, std::size_t n, StepPlace at, bool refining);

  const HeadBound& head_bound() const { return bound_; }
  // The largest excess over the bound before its allowance so far (-inf before a step).
  double largest_head_excess() const { return excess_; }

  // Checkpoint under "simulation/stability/" (nothing when the bound does not apply).
  void save(StateRecord& r) const;
  void restore(const StateRecord& r);

 private:
  HeadBound bound_;
  double excess_ = -std::numeric_limits<double>::infinity();
};

}  // namespace sphflood::integrate
