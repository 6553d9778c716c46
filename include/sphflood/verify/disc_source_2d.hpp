// Exact 2-D advection-diffusion of a uniform disc in uniform flow, free plane or walled channel [formulation §9.4].
#pragma once

#include "sphflood/core/types.hpp"

namespace sphflood::verify {

// Where the disc spreads.
enum class DiscDomain {
  kFreePlane,  // unbounded plane (advdiff2d_disc_{iso,aniso}_t*.csv)
  kChannel,    // no-flux walls at y = 0 and y = channel_width, unbounded in x (*_channel_*.csv)
};

// How the channel's reflected Gaussian is summed; both are exact, they differ in cost.
enum class ChannelSeries {
  kAuto,    // whichever needs fewer terms for this D t / W^2
  kImages,  // method of images: few terms when sqrt(4 D t) is small against W
  kCosine,  // its Poisson-summed twin, the cosine series: few terms when D t / W^2 is large
};

// Green's function of 1-D diffusion between reflecting walls at 0 and W, i.e. the concentration
// at y at time t from a unit line source at y_source in [0, W] [formulation §9.4; Carslaw & Jaeger 1959]:
//   images: sum_k [g(y - y_s - 2 W k) + g(y + y_s - 2 W k)],  g(s) = exp(-s^2/(4 D t)) / sqrt(4 pi D t)
//   cosine: (1/W) [1 + 2 sum_{n>=1} exp(-n^2 pi^2 D t / W^2) cos(n pi y / W) cos(n pi y_s / W)]
// Both series are truncated where their terms fall below 1e-18 of the leading one.
// Needs diffusivity * t > 0 and width > 0 (throws std::invalid_argument otherwise).
double channel_kernel(double y, double y_source, double width, double diffusivity, double t,
                      ChannelSeries series = ChannelSeries::kAuto);

// A uniform disc C = c0 (radius R, centre x_c at t = 0) carried by the uniform velocity U and
// spread by the diffusion tensor with D_L along U and D_T across it [formulation §9.4]:
//   C(x, t) = c0 * integral over the disc of G(x - x' - U t) dx',
//   G(xi, eta) = exp(-xi^2/(4 D_L t) - eta^2/(4 D_T t)) / (4 pi t sqrt(D_L D_T)),
// xi along U, eta across (x and y when U = 0). The integral across the disc's chords is exact,
//   c0/2 [erf((xi + w)/sqrt(4 D_L t)) - erf((xi - w)/sqrt(4 D_L t))],  w = R cos(phi) the half chord,
// and the one over y' = R sin(phi) uses Gauss-Legendre in phi, where the integrand is smooth
// (quadrature_order nodes, split into 32-node panels when sqrt(4 D t) is small against R, and
// restricted to the chords where the Gaussian exceeds ~1e-22 of its peak). Absolute error
// ~1e-15 c0. In the channel the y-Gaussian becomes channel_kernel (D_L then acts along x, and U
// must be along x). Limits: D_L = D_T = 0 or t <= 0 is the disc translated to x_c + U t (c0 on
// its rim); D_T = 0 < D_L is exact in closed form; D_L = 0 < D_T is rejected (std::invalid_argument),
// as is a disc that does not fit in the channel. In the channel a point just outside a wall
// gets the mirror value (the solution is even about the walls).
// Defaults: the reference files (R = 50 m at (200, 200) m, U = 2.9 m s^-1 along x, D = 1e4 m^2 s^-1,
// channel width 400 m; the anisotropic files have d_trans = 1e3).
struct DiscSource2D {
  double radius = 50.0;              // R, m
  Vec2 centre{200.0, 200.0};         // x_c at t = 0, m
  double c0 = 1.0;                   // kg m^-3
  Vec2 velocity{2.9, 0.0};           // U, m s^-1
  double d_long = 1.0e4;             // D_L along U, m^2 s^-1
  double d_trans = 1.0e4;            // D_T across U, m^2 s^-1
  DiscDomain domain = DiscDomain::kFreePlane;
  double channel_width = 400.0;      // W, m (kChannel only)
  ChannelSeries series = ChannelSeries::kAuto;
  int quadrature_order = 96;         // Gauss-Legendre nodes when one panel suffices

  double concentration(double x, double y, double t) const;
  Vec2 centre_at(double t) const { return centre + velocity * t; }
  double mass() const { return c0 * kPi * radius * radius; }  // kg m^-1 (per unit depth)
};

}  // namespace sphflood::verify
