// Periodic boundaries: validation of the box and the wrap of positions into it.
#include "sphflood/boundaries/periodic.hpp"

#include <cmath>
#include <sstream>

#include "sphflood/core/error.hpp"

namespace sphflood::boundaries {

namespace {

void check_axis(const char* axis, double lo, double hi) {
  if (std::isfinite(lo) && std::isfinite(hi) && hi > lo) return;
  std::ostringstream m;
  m << "periodic " << axis << ": the upper side must be above the lower one (got " << axis
    << "_lo = " << lo << " m, " << axis << "_hi = " << hi << " m)";
  throw InputError(m.str());
}

// lo + (c - lo) mod (hi - lo), landing in [lo, hi) also when rounding puts it on hi.
double wrap_coordinate(double c, double lo, double hi) {
  if (c >= lo && c < hi) return c;  // the usual case: untouched
  const double period = hi - lo;
  double w = c - period * std::floor((c - lo) / period);
  // (c - lo) / period can round so that w lands just outside by an ulp (e.g. c = lo - 1e-17
  // gives w = hi); the side is the same point of the periodic domain, so lo is exact.
  if (w >= hi || w < lo) w = lo;
  return w;
}

}  // namespace

void PeriodicBox::validate() const {
  if (x) check_axis("x", x_lo, x_hi);
  if (y) check_axis("y", y_lo, y_hi);
}

void wrap(const PeriodicBox& box, particles::FluidParticles& f, std::size_t n_fluid, int dim) {
  if (box.x)
    for (std::size_t i = 0; i < n_fluid; ++i) f.x[i] = wrap_coordinate(f.x[i], box.x_lo, box.x_hi);
  if (box.y && dim == 2)
    for (std::size_t i = 0; i < n_fluid; ++i) f.y[i] = wrap_coordinate(f.y[i], box.y_lo, box.y_hi);
}

}  // namespace sphflood::boundaries
