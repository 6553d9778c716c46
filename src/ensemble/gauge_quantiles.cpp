// gauges_quantiles.csv: P10/P50/P90 of depth and C per gauge and output time over the members'
// gauges.csv (the series are a few numbers per member, so they are held whole).
#include <algorithm>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "../run/output_files.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/ensemble/member_runner.hpp"
#include "sphflood/ensemble/reduction.hpp"

namespace sphflood::ensemble {

namespace fs = std::filesystem;

namespace {

struct Series {
  std::vector<double> depth, conc;  // one value per member, in member order
};

// The time-series block of one member's gauges.csv: (gauge, time) -> depth, C (dry: 0).
std::vector<std::tuple<std::string, double, double, double>> read_series(const fs::path& csv) {
  std::vector<std::tuple<std::string, double, double, double>> rows;
  std::ifstream in(csv);
  if (!in) return rows;  // a run without gauges
  std::string line;
  bool in_series = false;
  while (std::getline(in, line)) {
    if (line.rfind("time_s,gauge,", 0) == 0) {
      in_series = true;
      continue;
    }
    if (!in_series) continue;
    if (line.empty() || line[0] == '#') break;  // the summary block follows
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    while (f.size() < 7) f.emplace_back();
    const auto num = [](const std::string& s) { return s.empty() ? 0.0 : std::stod(s); };
    rows.emplace_back(f[1], num(f[0]), num(f[4]), num(f[6]));
  }
  return rows;
}

}  // namespace

bool reduce_gauges(const fs::path& dir, const std::vector<std::int64_t>& done) {
  // Keyed by (gauge order of first appearance, time) so the CSV keeps the members' order.
  std::vector<std::string> gauges;
  std::map<std::pair<std::size_t, double>, Series> series;
  for (const std::int64_t member : done) {
    for (const auto& [gauge, t, depth, conc] : read_series(member_dir(dir, member) / "gauges.csv")) {
      std::size_t g = 0;
      while (g < gauges.size() && gauges[g] != gauge) ++g;
      if (g == gauges.size()) gauges.push_back(gauge);
      Series& s = series[{g, t}];
      s.depth.push_back(depth);
      s.conc.push_back(conc);
    }
  }
  if (series.empty()) return false;
  std::ostringstream out;
  out << "# per gauge and output time over the completed members: quantiles (type 7) of depth m and "
         "concentration kg/m3, dry = 0\n";
  out << "gauge,time_s,members,depth_p10_m,depth_p50_m,depth_p90_m,concentration_p10_kg_m3,"
         "concentration_p50_kg_m3,concentration_p90_kg_m3\n";
  const auto q = [](std::vector<double> v, double p) {
    std::sort(v.begin(), v.end());
    return text::format_number(quantile_sorted(v, p), 10);
  };
  for (const auto& [key, s] : series) {
    out << gauges[key.first] << ',' << text::format_number(key.second, 10) << ',' << s.depth.size();
    for (double p : {0.1, 0.5, 0.9}) out << ',' << q(s.depth, p);
    for (double p : {0.1, 0.5, 0.9}) out << ',' << q(s.conc, p);
    out << '\n';
  }
  run::detail::write_text_atomic(dir / "gauges_quantiles.csv", out.str());
  return true;
}

}  // namespace sphflood::ensemble
