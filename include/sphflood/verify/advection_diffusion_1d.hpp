// Exact 1-D advection-diffusion in uniform flow: a box released at t = 0, and a continuous inflow source [formulation §9.1-9.2].
#pragma once

namespace sphflood::verify {

// Instantaneous finite source in uniform flow on the unbounded line [formulation §9.1; Crank
// 1975, The Mathematics of Diffusion, ch. 2, moved with the flow]: C(x, 0) = c0 on [x_a, x_b],
// 0 elsewhere, then
//   C(x, t) = (c0/2) [erf((x - x_a - u t) / (2 sqrt(D t))) - erf((x - x_b - u t) / (2 sqrt(D t)))].
// D = 0 (or t = 0) is the translated box, with c0/2 exactly on its two edges. Defaults: the
// reference files advdiff1d_box_D*_t*.csv (box [1000, 1500] m, c0 = 1 kg m^-3, u = 2 m s^-1).
struct BoxSource1D {
  double x_a = 1000.0;      // upstream edge of the box at t = 0, m
  double x_b = 1500.0;      // downstream edge, m (x_b > x_a)
  double c0 = 1.0;          // kg m^-3
  double u = 2.0;           // flow velocity, m s^-1
  double diffusivity = 0.0; // D, m^2 s^-1

  double concentration(double x, double t) const;
  double mass() const { return c0 * (x_b - x_a); }                 // integral of C dx, kg m^-2
  double centroid(double t) const { return 0.5 * (x_a + x_b) + u * t; }  // m
  // Second central moment (x_b - x_a)^2 / 12 + 2 D t, m^2.
  double variance(double t) const;
};

// Continuous source at the inlet of a semi-infinite channel x >= 0: C(0, t) = c0 for t > 0,
// C(x, 0) = 0 [Ogata & Banks 1961, USGS Prof. Paper 411-A; formulation §9.2]:
//   C(x, t) = (c0/2) [erfc((x - u t) / (2 sqrt(D t))) + exp(u x / D) erfc((x + u t) / (2 sqrt(D t)))].
// u x / D reaches 2000 in the reference cases, so the second term is evaluated overflow-free as
//   exp(-(x - u t)^2 / (4 D t)) erfcx((x + u t) / (2 sqrt(D t))).
// D = 0 is the step c0 H(u t - x) (c0/2 at the front x = u t). Upstream of the inlet (x <= 0,
// t > 0) returns the boundary value c0; t <= 0 returns the initial value 0.
// Defaults: advdiff1d_inflow_D*_t*.csv (c0 = 1 kg m^-3, u = 2 m s^-1).
struct OgataBanks1D {
  double c0 = 1.0;          // inlet concentration, kg m^-3
  double u = 2.0;           // flow velocity, m s^-1 (> 0: from the inlet into the channel)
  double diffusivity = 0.0; // D, m^2 s^-1

  double concentration(double x, double t) const;
  double front_position(double t) const { return u * t; }  // where C = c0/2 for D = 0, m
};

}  // namespace sphflood::verify
