// One machine-readable line per validation result, collected by scripts/update_verification.sh
// into docs/verification.md (so the numbers there come from the runs, not from hand).
#pragma once

#include <cstddef>
#include <cstdio>
#include <string>

namespace sphflood::validation {

// Prints "@verify<TAB>case<TAB>dimension<TAB>spacing_m<TAB>particles<TAB>steps<TAB>wall_s<TAB>metrics<TAB>target".
inline void record(const std::string& name, int dim, double spacing_m, std::size_t particles,
                   long steps, double wall_s, const std::string& metrics, const std::string& target) {
  std::printf("@verify\t%s\t%d\t%g\t%zu\t%ld\t%.2f\t%s\t%s\n", name.c_str(), dim, spacing_m, particles,
              steps, wall_s, metrics.c_str(), target.c_str());
}

inline std::string fmt(const char* format, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, value);
  return buffer;
}

}  // namespace sphflood::validation
