// The ensemble reduction: the completed members' envelopes, read back in member order a block of
// rows at a time, into exceedance-probability maps, quantile maps, the mean of max C and gauge
// quantiles. Memory is the output maps plus one block of every member (the block shrinks as M
// grows), so it does not grow with M; reading in member order makes the result independent of
// which rank or thread ran which member.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "sphflood/ensemble/sampling.hpp"

namespace sphflood::ensemble {

// The Hyndman-Fan type 7 quantile (linear between order statistics, R's default) of sorted
// values, q in [0, 1]; +inf values (never arrived) give +inf when the quantile touches them.
double quantile_sorted(const std::vector<double>& sorted, double q);

// One probability map and its largest cell, with the Monte Carlo standard error there,
// sqrt(p (1 - p) / M).
struct ProbabilityMap {
  std::string file;
  std::string field;  // "depth" | "concentration"
  double threshold = 0.0;
  double max_p = 0.0;
  int col = -1, row = -1;  // the largest cell (first in row-major order)
  double x = 0.0, y = 0.0;  // its centre in map coordinates
  double standard_error = 0.0;
};

struct ReductionResult {
  std::int64_t members = 0;  // reduced
  std::vector<ProbabilityMap> maps;
  std::vector<std::string> files;  // every file written, relative to the folder
  int rows_per_block = 0;
};

// Reduces the members `done` (completed, ascending) of the ensemble in `dir` into its maps:
// p_depth_gt_<d>.tif, p_concentration_gt_<C>.tif (share of members whose max exceeds the
// threshold, strictly; nodata where no member was wet), mean_max_concentration.tif,
// max_concentration_p10/p50/p90.tif, arrival_time_p10/p50/p90.tif and
// flood_arrival_time_p10/p50/p90.tif (type 7 quantiles; a dry member counts as C = 0, one never
// reached as arrival +inf, nodata where the quantile is inf), and gauges_quantiles.csv when the
// members have gauges. `memory_bytes` bounds a block.
ReductionResult reduce_members(const std::filesystem::path& dir, const std::vector<std::int64_t>& done,
                               const EnsemblePlan& plan, std::size_t memory_bytes = std::size_t{256} << 20);

// gauges_quantiles.csv from the members' gauges.csv: per gauge and output time, P10/P50/P90 of
// depth and C (dry: 0). Returns false (nothing written) when the members have no gauges.
bool reduce_gauges(const std::filesystem::path& dir, const std::vector<std::int64_t>& done);

}  // namespace sphflood::ensemble
