// The time tag in the names of the per-output-time files (depth_t000400.tif, particles_...h5).
#pragma once

#include <string>

namespace sphflood::io {

// Output times are k * every for k = 0, 1, ... below the duration, and the duration itself. The
// tag is "t" and the time in seconds, six integer digits at least, and as many decimals (0, 3, 6
// or 9) as the run's times need:
//   - the fewest that write every output time exactly (every and duration multiples of
//     10^-decimals): t000400 when all are whole seconds, t000001.500 for 0.5 s apart;
//   - when no such count exists (every = 1/3 s), the fewest that step at most 1 % of the
//     shortest gap between two output times, so that no two names collide.
// Every tag of a run has the same width, so the names sort in time order.
class TimeTag {
 public:
  TimeTag(double every, double duration);
  std::string operator()(double t) const;
  int decimals() const { return decimals_; }

 private:
  int decimals_ = 0;
};

}  // namespace sphflood::io
