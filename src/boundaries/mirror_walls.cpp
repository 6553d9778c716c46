// Wall-slip option names.
#include "sphflood/boundaries/mirror_walls.hpp"

#include "sphflood/core/error.hpp"

namespace sphflood::boundaries {

WallSlip wall_slip_from_name(const std::string& name) {
  if (name == "free_slip") return WallSlip::kFreeSlip;
  if (name == "no_slip") return WallSlip::kNoSlip;
  throw InputError("walls.slip must be \"free_slip\" or \"no_slip\" (got \"" + name + "\")");
}

}  // namespace sphflood::boundaries
