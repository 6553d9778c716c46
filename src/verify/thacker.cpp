// Bed, free surface, depth and velocity of Thacker's planar oscillation.
#include "sphflood/verify/thacker.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sphflood::verify {

double ThackerPlanar::omega() const { return std::sqrt(2.0 * g * h0) / a; }

double ThackerPlanar::period() const { return 2.0 * kPi / omega(); }

double ThackerPlanar::bed(double x, double y) const {
  const double big_x = x - 0.5 * length;
  const double big_y = y - 0.5 * length;
  return h0 * ((big_x * big_x + big_y * big_y) / (a * a) - 1.0);
}

double ThackerPlanar::surface(double x, double y, double t) const {
  const double big_x = x - 0.5 * length;
  const double big_y = y - 0.5 * length;
  const double phase = omega() * t;
  return eta * h0 / (a * a) * (2.0 * big_x * std::cos(phase) + 2.0 * big_y * std::sin(phase) - eta);
}

double ThackerPlanar::depth(double x, double y, double t) const {
  return std::max(surface(x, y, t) - bed(x, y), 0.0);
}

Vec2 ThackerPlanar::velocity(double t) const {
  const double w = omega();
  return Vec2(-eta * w * std::sin(w * t), eta * w * std::cos(w * t));
}

ShallowState2D ThackerPlanar::state(double x, double y, double t) const {
  const double h = depth(x, y, t);
  if (h <= 0.0) return {0.0, 0.0, 0.0};
  const Vec2 velocity_now = velocity(t);
  return {h, velocity_now.x(), velocity_now.y()};
}

Vec2 ThackerPlanar::wet_centre(double t) const {
  const double phase = omega() * t;
  return Vec2(0.5 * length + eta * std::cos(phase), 0.5 * length + eta * std::sin(phase));
}

double ThackerPlanar::volume() const { return 0.5 * kPi * a * a * h0; }

double ThackerPlanar::max_depth(double x, double y) const {
  const double r = std::hypot(x - 0.5 * length, y - 0.5 * length);
  return std::max(h0 * (a * a - (r - eta) * (r - eta)) / (a * a), 0.0);
}

double ThackerPlanar::max_surface(double x, double y) const {
  const double r = std::hypot(x - 0.5 * length, y - 0.5 * length);
  return eta * h0 * (2.0 * r - eta) / (a * a);
}

double ThackerPlanar::arrival(double x, double y, double depth) const {
  constexpr double kNever = std::numeric_limits<double>::infinity();
  const double big_x = x - 0.5 * length, big_y = y - 0.5 * length;
  const double r = std::hypot(big_x, big_y);
  const double reach2 = a * a * (1.0 - depth / h0);  // rho^2 at which h = depth
  if (reach2 < 0.0) return kNever;
  if (r == 0.0) return eta * eta <= reach2 ? 0.0 : kNever;  // rho = eta at every time
  const double kappa = (r * r + eta * eta - reach2) / (2.0 * r * eta);
  if (kappa <= -1.0) return 0.0;
  if (kappa > 1.0) return kNever;
  const double alpha = std::acos(kappa);
  double phi = std::atan2(big_y, big_x);
  if (phi < 0.0) phi += 2.0 * kPi;
  if (phi <= alpha || phi >= 2.0 * kPi - alpha) return 0.0;
  return (phi - alpha) / omega();
}

}  // namespace sphflood::verify
