// Box-source and Ogata-Banks solutions of the 1-D advection-diffusion equation.
#include "sphflood/verify/advection_diffusion_1d.hpp"

#include <algorithm>
#include <cmath>

#include "sphflood/verify/special_functions.hpp"

namespace sphflood::verify {

double BoxSource1D::concentration(double x, double t) const {
  const double shift = u * std::max(t, 0.0);
  const double a = x - x_a - shift;  // distance past the upstream edge
  const double b = x - x_b - shift;  // distance past the downstream edge
  if (diffusivity <= 0.0 || t <= 0.0) {
    // Pure translation; the edges take the mean of the two sides, the D -> 0 limit of erf.
    if (a < 0.0 || b > 0.0) return 0.0;
    if (a == 0.0 || b == 0.0) return 0.5 * c0;
    return c0;
  }
  const double scale = 2.0 * std::sqrt(diffusivity * t);
  return 0.5 * c0 * erf_difference(a / scale, b / scale);
}

double BoxSource1D::variance(double t) const {
  const double width = x_b - x_a;
  return width * width / 12.0 + 2.0 * diffusivity * t;
}

double OgataBanks1D::concentration(double x, double t) const {
  if (t <= 0.0) return 0.0;
  if (x <= 0.0) return c0;
  const double offset = x - u * t;
  if (diffusivity <= 0.0) {
    if (offset < 0.0) return c0;
    return offset == 0.0 ? 0.5 * c0 : 0.0;
  }
  const double scale = 2.0 * std::sqrt(diffusivity * t);
  const double z_minus = offset / scale;
  const double z_plus = (x + u * t) / scale;
  // z_plus > 0 here (x > 0, u >= 0), so erfcx(z_plus) <= 1 and the product cannot overflow.
  return 0.5 * c0 * (std::erfc(z_minus) + std::exp(-z_minus * z_minus) * erfcx(z_plus));
}

}  // namespace sphflood::verify
