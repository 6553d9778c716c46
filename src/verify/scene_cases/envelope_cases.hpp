// The envelope cases (private to src/verify/scene_cases): the forecast's envelope rasters of
// Ritter, Stoker and Thacker against their exact envelopes, for each surface estimate.
#pragma once

#include <vector>

#include "sphflood/verify/cases.hpp"

namespace sphflood::verify::detail {

void add_envelope_cases(std::vector<CaseInfo>& out);

}  // namespace sphflood::verify::detail
