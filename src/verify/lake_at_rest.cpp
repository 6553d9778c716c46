// Bed and depth of the lake-at-rest bump cases.
#include "sphflood/verify/lake_at_rest.hpp"

#include <algorithm>

namespace sphflood::verify {

double LakeAtRestBump::bed(double x) const {
  const double dx = x - bump_centre;
  return std::max(0.0, bump_height - bump_curvature * dx * dx);
}

double LakeAtRestBump::depth(double x) const { return std::max(0.0, surface - bed(x)); }

ShallowState1D LakeAtRestBump::state(double x) const { return {depth(x), 0.0}; }

}  // namespace sphflood::verify
