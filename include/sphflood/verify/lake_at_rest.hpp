// Lake at rest over the SWASHES parabolic bump, immersed or emerged: the well-balancing test [SWASHES §3.1.1].
#pragma once

#include "sphflood/verify/shallow_state.hpp"

namespace sphflood::verify {

// Still water over z(x) = max(0, z_b - k (x - x_b)^2) with a flat free surface eta:
// h = max(0, eta - z), u = 0, for all t [Delestre et al. 2013, SWASHES §3.1.1, doi:10.1002/fld.3741].
// Defaults: the SWASHES bump on [0, 25] m (x_b = 10 m, z_b = 0.2 m, k = 0.05 m^-1) and eta = 0.5 m.
struct LakeAtRestBump {
  double surface = 0.5;         // eta, m
  double bump_centre = 10.0;    // x_b, m
  double bump_height = 0.2;     // z_b, m
  double bump_curvature = 0.05; // k, m^-1

  // eta = 0.5 m: the bump stays under water (lake_at_rest_immersed.csv).
  static LakeAtRestBump immersed() { return LakeAtRestBump{}; }
  // eta = 0.1 m: the bump top is a dry island for |x - 10| < sqrt(2) (lake_at_rest_emerged.csv).
  static LakeAtRestBump emerged() {
    LakeAtRestBump lake;
    lake.surface = 0.1;
    return lake;
  }

  double bed(double x) const;          // z(x), m
  double depth(double x) const;        // h(x) = max(0, eta - z(x)), m
  ShallowState1D state(double x) const;  // {h, 0}; time-independent
};

}  // namespace sphflood::verify
