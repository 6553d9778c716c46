// Exact 1-D dam breaks on a flat frictionless bed: Stoker (wet downstream) and Ritter (dry) [formulation §9.3].
#pragma once

#include "sphflood/core/types.hpp"
#include "sphflood/verify/shallow_state.hpp"

namespace sphflood::verify {

// Parameters of the Stoker problem; the defaults are the case of formulation §9.3 and the
// reference file stoker_wet_t50.csv (C = 0.7 upstream, 0.5 downstream as in Tian et al. 2022).
struct StokerParameters {
  double h_left = 10.0;   // upstream depth h_L, m
  double h_right = 5.0;   // downstream depth h_R, m (0 < h_R <= h_L; h_R = 0 is Ritter)
  double x0 = 1000.0;     // dam position, m
  double c_left = 0.7;    // passive tracer upstream of the dam, kg m^-3
  double c_right = 0.5;   // passive tracer downstream of the dam, kg m^-3
  double g = kGravity;    // m s^-2
};

// Stoker's wet-bed dam break [Stoker 1957, Water Waves; SWASHES §4.1.1, doi:10.1002/fld.3741]:
// a rarefaction into the reservoir, a constant middle state (h_m, u_m) and a bore into still water.
// With c_L = sqrt(g h_L) the middle depth solves
//   f(h_m) = 2 (c_L - sqrt(g h_m)) - (h_m - h_R) sqrt(g (h_m + h_R) / (2 h_m h_R)) = 0
// (Riemann invariant through the fan, Rankine-Hugoniot across the bore); then
// u_m = 2 (c_L - c_m), c_m = sqrt(g h_m), and the bore speed is S = sqrt(g h_m (h_m + h_R) / (2 h_R)).
// The root is found once, in the constructor, to ~1e-13 relative (bisection, then Newton).
class StokerDamBreak {
 public:
  // Throws std::invalid_argument unless 0 < h_right <= h_left and g > 0.
  explicit StokerDamBreak(const StokerParameters& parameters = {});

  const StokerParameters& parameters() const { return parameters_; }
  double h_middle() const { return h_m_; }
  double u_middle() const { return u_m_; }
  double c_middle() const { return c_m_; }
  double shock_speed() const { return shock_speed_; }

  // With xi = (x - x0) / t [formulation §9.3]:
  //   xi <= -c_L:              h = h_L, u = 0
  //   -c_L < xi <= u_m - c_m:  h = (2 c_L - xi)^2 / (9 g), u = 2 (c_L + xi) / 3
  //   u_m - c_m < xi < S:      h = h_m, u = u_m
  //   xi >= S:                 h = h_R, u = 0
  // For t <= 0 the initial state (h_L for x <= x0, h_R beyond).
  ShallowState1D state(double x, double t) const;

  double rarefaction_head(double t) const;  // x0 - c_L t
  double rarefaction_tail(double t) const;  // x0 + (u_m - c_m) t
  double contact_position(double t) const;  // x0 + u_m t, where a passive tracer jumps
  double shock_position(double t) const;    // x0 + S t

  // Passive tracer with D = 0: c_left behind the contact, c_right ahead of it, their mean on it.
  double tracer(double x, double t) const;

  // Envelopes at a fixed x over [0, t_end]. The depth there is monotone in time: it falls
  // upstream of the dam (h_L, the fan, h_m) and rises downstream (h_R, h_m behind the bore,
  // the fan where it reaches past the dam), so the maximum is h_L upstream and h(x, t_end)
  // downstream.
  double max_depth(double x, double t_end) const;
  // The first time h(x, t) >= depth: 0 where the initial state reaches it, the bore's passage
  // (x - x0) / S where h_m does, the fan's (x - x0) / (2 c_L - 3 sqrt(g depth)) where only the
  // fan does (u_m > c_m); +infinity where it never does.
  double arrival(double x, double depth) const;

 private:
  StokerParameters parameters_;
  double c_l_ = 0.0, h_m_ = 0.0, c_m_ = 0.0, u_m_ = 0.0, shock_speed_ = 0.0;
};

// The middle depth h_m of the Stoker problem, the root of f above on [h_R, h_L]; exposed so that
// tests can check it against formulation §9.3 directly. Same preconditions as StokerDamBreak.
double stoker_middle_depth(double h_left, double h_right, double g = kGravity);

// Ritter's dry-bed dam break [Ritter 1892; SWASHES §4.1.2]: with c_L = sqrt(g h_L), xi = (x - x0)/t,
//   xi <= -c_L:            h = h_L, u = 0
//   -c_L < xi < 2 c_L:     h = (2 c_L - xi)^2 / (9 g), u = 2 (c_L + xi) / 3
//   xi >= 2 c_L:           h = 0, u = 0 (dry: the velocity is written 0, as in ritter_dry_t50.csv)
// Defaults: formulation §9.3 (h_L = 10 m, dam at 1000 m, tracer 0.7 kg m^-3 wherever wet).
struct RitterDamBreak {
  double h_left = 10.0;  // m
  double x0 = 1000.0;    // m
  double c_left = 0.7;   // tracer carried by the reservoir water, kg m^-3
  double g = kGravity;   // m s^-2

  // For t <= 0 the initial state (h_L for x <= x0, dry beyond).
  ShallowState1D state(double x, double t) const;
  double head_position(double t) const;   // x0 - c_L t
  double front_position(double t) const;  // x0 + 2 c_L t, the wet/dry front
  double tracer(double x, double t) const;  // c_left where wet, 0 where dry

  // Envelopes at a fixed x over [0, t_end]: the depth falls in time upstream of the dam and
  // rises downstream (the fan deepens as xi = (x - x0) / t shrinks), so the maximum is h_L
  // upstream and h(x, t_end) downstream.
  double max_depth(double x, double t_end) const;
  // The first time h(x, t) >= depth: 0 upstream (depth <= h_L), (x - x0) / (2 c_L - 3 sqrt(g
  // depth)) downstream; +infinity where the fan never reaches it (depth >= 4 h_L / 9).
  double arrival(double x, double depth) const;
};

}  // namespace sphflood::verify
