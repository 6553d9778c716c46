// Small text helpers: edit distance and "did you mean" suggestions for keys and options.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace sphflood::text {

// Levenshtein distance (insert, delete, substitute each cost 1).
std::size_t edit_distance(std::string_view a, std::string_view b);

// The candidate closest to `word`, or "" when none is reasonably close
// (distance larger than a third of the word's length, at least 2).
std::string nearest(std::string_view word, const std::vector<std::string>& candidates);

// Formats a number with up to `digits` significant digits, no trailing zeros.
std::string format_number(double value, int digits = 10);

}  // namespace sphflood::text
