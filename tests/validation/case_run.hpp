// The validation tests run the library's verification cases (src/verify/cases) at the spacing
// each was calibrated at and assert their records; `sphflood verify` runs the same cases at
// several spacings for docs/verification.md.
#pragma once

#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "sphflood/verify/cases.hpp"

namespace sphflood::validation {

// Runs the named case at `spacing` (its reference spacing when negative) and prints its record.
inline verify::CaseRecord run_case(const std::string& name, double spacing = -1.0) {
  const verify::CaseInfo* info = verify::find_case(name);
  if (!info) {
    ADD_FAILURE() << "no verification case '" << name << "'";
    return {};
  }
  const double dx = spacing < 0.0 ? verify::reference_spacing(*info) : spacing;
  verify::CaseRecord r = verify::run_case(*info, dx);
  std::printf("%s at %g m: E1 %.4e (%s), mass error %.1e, C [%g, %g], %zu particles, %ld steps, %.1f s\n",
              name.c_str(), dx, r.e1, r.field.c_str(), r.mass_error, r.min_c, r.max_c, r.particles, r.steps,
              r.wall_s);
  for (const auto& [key, value] : r.metrics) std::printf("  %s %.6g\n", key.c_str(), value);
  return r;
}

// The record's own targets (the same ones `sphflood verify` applies), with what was missed.
inline void expect_passed(const verify::CaseRecord& r) {
  std::string missed;
  for (const auto& f : r.failures) missed += "\n  " + f;
  EXPECT_TRUE(r.passed) << r.case_name << " at " << r.spacing_m << " m missed:" << missed;
}

}  // namespace sphflood::validation
