// Straight axis-aligned walls (the domain box) by mirror ghost particles, free- or no-slip.
#pragma once

#include <array>
#include <limits>
#include <string>

namespace sphflood::boundaries {

enum class WallSlip { kFreeSlip, kNoSlip };
WallSlip wall_slip_from_name(const std::string& name);  // "free_slip" | "no_slip"

// Up to four walls: x = x_min, x = x_max (the two ends in 1-D), y = y_min, y = y_max. A fluid
// particle within reach of a wall gets a ghost at its mirror image (the first ghost of the
// modified virtual boundary particles of formulation §4.1, which for a straight wall is the
// point reflection 2 x_v - x_i), with the same mass, density, h and Omega and the normal
// velocity reversed (free slip) or the whole velocity reversed (no slip); near a corner the
// doubly mirrored ghost is added too. Concentration is copied, so walls carry no diffusive flux.
struct MirrorWalls {
  static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  // kNone (NaN) disables a wall.
  double x_min = kNone, x_max = kNone, y_min = kNone, y_max = kNone;
  WallSlip slip = WallSlip::kFreeSlip;

  bool any() const { return x_min == x_min || x_max == x_max || y_min == y_min || y_max == y_max; }
};

}  // namespace sphflood::boundaries
