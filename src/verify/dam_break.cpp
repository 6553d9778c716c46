// Stoker and Ritter dam-break solutions: middle-state root finding and the self-similar profiles.
#include "sphflood/verify/dam_break.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace sphflood::verify {

namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

void check_stoker(double h_left, double h_right, double g) {
  if (!(h_right > 0.0 && h_right <= h_left && g > 0.0)) {
    throw std::invalid_argument("Stoker dam break needs 0 < h_right <= h_left and g > 0 (got h_left = " +
                                std::to_string(h_left) + ", h_right = " + std::to_string(h_right) +
                                ", g = " + std::to_string(g) + "); use RitterDamBreak for h_right = 0");
  }
}

// The rarefaction fan shared by both solutions [formulation §9.3].
ShallowState1D fan(double xi, double c_l, double g) {
  const double c = (2.0 * c_l - xi) / 3.0;  // local celerity sqrt(g h)
  return {c * c / g, 2.0 * (c_l + xi) / 3.0};
}

}  // namespace

double stoker_middle_depth(double h_left, double h_right, double g) {
  check_stoker(h_left, h_right, g);
  if (h_right == h_left) return h_left;  // no dam: still water
  const double c_l = std::sqrt(g * h_left);
  const auto f = [&](double h) {
    return 2.0 * (c_l - std::sqrt(g * h)) -
           (h - h_right) * std::sqrt(g * (h + h_right) / (2.0 * h * h_right));
  };
  // f' from d/dh sqrt(q) = -g / (4 h^2 sqrt(q)) with q = g (h + h_R) / (2 h h_R).
  const auto df = [&](double h) {
    const double root_q = std::sqrt(g * (h + h_right) / (2.0 * h * h_right));
    return -std::sqrt(g / h) - root_q + (h - h_right) * g / (4.0 * h * h * root_q);
  };

  // f(h_R) = 2 (c_L - c_R) > 0 and f(h_L) < 0, and f decreases monotonically in between, so the
  // bracket always holds the single root. Bisection first makes Newton safe; Newton then gives
  // the last digits quadratically (SWASHES stops at a 1e-6 bisection, which the reference README
  // measures as a 4.4e-7 difference).
  double low = h_right, high = h_left;
  for (int k = 0; k < 30; ++k) {
    const double mid = 0.5 * (low + high);
    (f(mid) > 0.0 ? low : high) = mid;
  }
  double h = 0.5 * (low + high);
  for (int k = 0; k < 50; ++k) {
    const double value = f(h);
    if (value == 0.0) break;
    (value > 0.0 ? low : high) = h;
    double next = h - value / df(h);
    if (!(next > low && next < high)) next = 0.5 * (low + high);  // keep the iterate bracketed
    const double step = std::abs(next - h);
    h = next;
    if (step <= 1e-14 * h) break;
  }
  return h;
}

StokerDamBreak::StokerDamBreak(const StokerParameters& parameters) : parameters_(parameters) {
  const auto& p = parameters_;
  h_m_ = stoker_middle_depth(p.h_left, p.h_right, p.g);
  c_l_ = std::sqrt(p.g * p.h_left);
  c_m_ = std::sqrt(p.g * h_m_);
  u_m_ = 2.0 * (c_l_ - c_m_);
  shock_speed_ = std::sqrt(p.g * h_m_ * (h_m_ + p.h_right) / (2.0 * p.h_right));
}

ShallowState1D StokerDamBreak::state(double x, double t) const {
  const auto& p = parameters_;
  if (t <= 0.0) return {x <= p.x0 ? p.h_left : p.h_right, 0.0};
  const double xi = (x - p.x0) / t;
  if (xi <= -c_l_) return {p.h_left, 0.0};
  if (xi <= u_m_ - c_m_) return fan(xi, c_l_, p.g);
  if (xi < shock_speed_) return {h_m_, u_m_};
  return {p.h_right, 0.0};
}

double StokerDamBreak::rarefaction_head(double t) const { return parameters_.x0 - c_l_ * t; }
double StokerDamBreak::rarefaction_tail(double t) const {
  return parameters_.x0 + (u_m_ - c_m_) * t;
}
double StokerDamBreak::contact_position(double t) const { return parameters_.x0 + u_m_ * t; }
double StokerDamBreak::shock_position(double t) const {
  return parameters_.x0 + shock_speed_ * t;
}

double StokerDamBreak::tracer(double x, double t) const {
  const double contact = contact_position(std::max(t, 0.0));
  if (x < contact) return parameters_.c_left;
  if (x > contact) return parameters_.c_right;
  return 0.5 * (parameters_.c_left + parameters_.c_right);
}

double StokerDamBreak::max_depth(double x, double t_end) const {
  if (x <= parameters_.x0) return parameters_.h_left;
  return state(x, t_end).h;
}

double StokerDamBreak::arrival(double x, double depth) const {
  const auto& p = parameters_;
  if (x <= p.x0) return depth <= p.h_left ? 0.0 : kInfinity;
  if (depth <= p.h_right) return 0.0;
  if (depth <= h_m_) return (x - p.x0) / shock_speed_;
  // Deeper than h_m: only the fan, where it reaches downstream of the dam (0 < xi < u_m - c_m).
  const double xi = 2.0 * c_l_ - 3.0 * std::sqrt(p.g * depth);
  return xi > 0.0 && xi < u_m_ - c_m_ ? (x - p.x0) / xi : kInfinity;
}

ShallowState1D RitterDamBreak::state(double x, double t) const {
  if (t <= 0.0) return {x <= x0 ? h_left : 0.0, 0.0};
  const double c_l = std::sqrt(g * h_left);
  const double xi = (x - x0) / t;
  if (xi <= -c_l) return {h_left, 0.0};
  if (xi < 2.0 * c_l) return fan(xi, c_l, g);
  return {0.0, 0.0};
}

double RitterDamBreak::head_position(double t) const { return x0 - std::sqrt(g * h_left) * t; }
double RitterDamBreak::front_position(double t) const {
  return x0 + 2.0 * std::sqrt(g * h_left) * t;
}

double RitterDamBreak::tracer(double x, double t) const {
  return state(x, t).h > 0.0 ? c_left : 0.0;
}

double RitterDamBreak::max_depth(double x, double t_end) const {
  return x <= x0 ? h_left : state(x, t_end).h;
}

double RitterDamBreak::arrival(double x, double depth) const {
  if (x <= x0) return depth <= h_left ? 0.0 : kInfinity;
  const double xi = 2.0 * std::sqrt(g * h_left) - 3.0 * std::sqrt(g * depth);  // the fan's xi at that depth
  return xi > 0.0 ? (x - x0) / xi : kInfinity;
}

}  // namespace sphflood::verify
