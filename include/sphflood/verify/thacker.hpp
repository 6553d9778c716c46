// Thacker's planar free surface oscillating in a paraboloid, 2-D, frictionless [SWASHES §4.2.2].
#pragma once

#include "sphflood/core/types.hpp"
#include "sphflood/verify/shallow_state.hpp"

namespace sphflood::verify {

// Thacker's planar solution [Thacker 1981 JFM 107:499; SWASHES §4.2.2, 2D type 1, domain 1,
// choice 2]. With X = x - L/2, Y = y - L/2 and omega = sqrt(2 g h0) / a:
//   bed      z(x, y)    = h0 ((X^2 + Y^2) / a^2 - 1)
//   surface  zeta(x,y,t) = (eta h0 / a^2) (2 X cos(omega t) + 2 Y sin(omega t) - eta)
//   depth    h = max(zeta - z, 0) = h0 (a^2 - rho^2) / a^2 inside the wet disc, rho the distance
//            to its centre (L/2 + eta cos(omega t), L/2 + eta sin(omega t)); radius a
//   velocity u = -eta omega sin(omega t), v = eta omega cos(omega t), uniform over the wet disc.
// Defaults: the SWASHES case of thacker_planar_*.csv (a = 1, h0 = 0.1, L = 4, eta = 0.5 m).
struct ThackerPlanar {
  double a = 1.0;        // radius of the wet disc (and paraboloid scale), m
  double h0 = 0.1;       // depth at the disc centre, m
  double length = 4.0;   // side L of the square domain [0, L]^2, m
  double eta = 0.5;      // radius of the circle the disc centre moves on, m
  double g = kGravity;   // m s^-2

  double omega() const;   // sqrt(2 g h0) / a, s^-1
  double period() const;  // T = 2 pi / omega, s
  double bed(double x, double y) const;
  double surface(double x, double y, double t) const;  // the plane zeta, also over dry ground
  double depth(double x, double y, double t) const;
  Vec2 velocity(double t) const;  // the uniform velocity of the wet region
  // h, and u, v on wet points; u = v = 0 where h = 0, as written in the reference files.
  ShallowState2D state(double x, double y, double t) const;
  Vec2 wet_centre(double t) const;
  double volume() const;  // integral of h over the plane, pi a^2 h0 / 2, constant in time

  // Envelopes over a period at a point at distance R from the basin centre, angle phi
  // (X = R cos phi, Y = R sin phi). With rho the distance to the wet centre,
  //   h = h0 (a^2 - rho^2) / a^2,  rho^2 = R^2 + eta^2 - 2 R eta cos(omega t - phi),
  // largest at omega t = phi (rho = |R - eta|), where the surface zeta peaks too:
  //   max h    = max(h0 (a^2 - (R - eta)^2) / a^2, 0)      (wet for |R - eta| < a)
  //   max zeta = eta h0 (2 R - eta) / a^2                   (the level, where ever wet)
  double max_depth(double x, double y) const;
  double max_surface(double x, double y) const;
  // The first t >= 0 with h >= depth: h >= depth where cos(omega t - phi) >= kappa,
  // kappa = (R^2 + eta^2 - a^2 (1 - depth / h0)) / (2 R eta), i.e. within alpha = acos(kappa)
  // of phi; 0 where that window holds t = 0, (phi - alpha) / omega otherwise (phi in
  // [0, 2 pi)), +infinity where h never reaches the depth.
  double arrival(double x, double y, double depth) const;
};

}  // namespace sphflood::verify
