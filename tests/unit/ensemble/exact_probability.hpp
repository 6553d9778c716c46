// Helpers of the ensemble tests that compare probability maps from whole `sphflood ensemble` runs
// with exact probabilities: the members' table, binomial standard errors, the maps of a subset of
// the members (read back by support/raster_readback.hpp) and the slope of an error against M.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "sphflood/ensemble/reduction.hpp"
#include "support/raster_readback.hpp"

namespace sphflood::testing {

// members.csv as one map of column name to value per member, in member order.
inline std::vector<std::map<std::string, std::string>> read_members_csv(const std::filesystem::path& dir) {
  std::ifstream in(dir / "members.csv");
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string field; std::getline(hs, field, ',');) header.push_back(field);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::map<std::string, std::string> row;
    std::size_t k = 0;
    for (std::string field; std::getline(ls, field, ',') && k < header.size(); ++k) row[header[k]] = field;
    rows.push_back(row);
  }
  return rows;
}

// The binomial standard error sqrt(p (1 - p) / M) of a share p estimated from M members.
inline double binomial_se(double p, std::int64_t m) { return std::sqrt(p * (1.0 - p) / static_cast<double>(m)); }

// A map's fraction against the exact one, in binomial standard errors of its M members: the
// cells tallied (where the exact fraction is uncertain), those beyond 3 SE, and the largest.
struct StandardErrorTally {
  int uncertain = 0, beyond = 0;
  double worst = 0.0;
  void add(double got, double exact, std::int64_t m) {
    ++uncertain;
    const double z = std::abs(got - exact) / binomial_se(exact, m);
    worst = std::max(worst, z);
    beyond += z > 3.0;
  }
};

// The probability map of `members` alone, through the ensemble's own reduction: a folder in
// `scratch` whose members/ links to the ensemble's, reduced there.
inline std::vector<double> subset_map(const std::filesystem::path& ensemble, const std::filesystem::path& scratch,
                                      const std::vector<std::int64_t>& members, const ensemble::EnsemblePlan& plan,
                                      const std::string& map_file) {
  std::filesystem::remove_all(scratch);
  std::filesystem::create_directories(scratch);
  std::filesystem::create_directory_symlink(std::filesystem::absolute(ensemble / "members"), scratch / "members");
  ensemble::reduce_members(scratch, members, plan);
  return values_or_zero(scratch / map_file);
}

// Least-squares slope of log error against log M.
inline double log_log_slope(const std::vector<double>& ms, const std::vector<double>& errors) {
  const double n = static_cast<double>(ms.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t k = 0; k < ms.size(); ++k) {
    const double x = std::log(ms[k]), y = std::log(errors[k]);
    sx += x, sy += y, sxx += x * x, sxy += x * y;
  }
  return (n * sxy - sx * sy) / (n * sxx - sx * sx);
}

}  // namespace sphflood::testing
