// The ensemble reduction: member envelopes read back block by block, in member order, into
// probability, quantile and mean maps through the forecast's GeoTIFF writer.
#include "sphflood/ensemble/reduction.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/ensemble/member_runner.hpp"
#include "sphflood/io/raster_reader.hpp"
#include "sphflood/io/raster_writer.hpp"

namespace sphflood::ensemble {

namespace fs = std::filesystem;

double quantile_sorted(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double h = q * static_cast<double>(sorted.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(h));
  const double frac = h - static_cast<double>(lo);
  if (lo + 1 >= sorted.size() || frac == 0.0) return sorted[lo];
  const double a = sorted[lo], b = sorted[lo + 1];
  if (std::isinf(b)) return b;  // inf - a would be fine, but a + frac * inf is the intent spelled out
  return a + frac * (b - a);
}

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kQuantiles[3] = {0.1, 0.5, 0.9};
constexpr const char* kQuantileNames[3] = {"p10", "p50", "p90"};

// The maps being accumulated over the whole grid (their size is the grid's, not M's).
struct Maps {
  std::vector<std::vector<std::uint32_t>> depth_counts, conc_counts;  // per threshold
  std::vector<std::uint8_t> wet_any;
  std::vector<double> sum_max_conc;
  std::vector<float> conc_q[3], arrival_q[3], flood_q[3];
};

float to_cell(double v) { return std::isfinite(v) ? static_cast<float>(v) : io::kNodata; }

// One block of rows [row0, row0 + rows): every member's three envelopes, then cell by cell.
void reduce_block(const fs::path& dir, const std::vector<std::int64_t>& done, const EnsemblePlan& plan,
                  const terrain::GeoReference& grid, int row0, int rows, Maps& maps) {
  const std::size_t m = done.size(), cells = static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(rows);
  const std::size_t offset = static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(row0);
  std::vector<std::vector<float>> depth(m), conc(m), arrival(m), flood(m);
  for (std::size_t i = 0; i < m; ++i) {
    const fs::path md = member_dir(dir, done[i]);
    depth[i] = io::read_raster_rows(md / "max_depth.tif", grid, row0, rows);
    conc[i] = io::read_raster_rows(md / "max_concentration.tif", grid, row0, rows);
    arrival[i] = io::read_raster_rows(md / "arrival_time.tif", grid, row0, rows);
    flood[i] = io::read_raster_rows(md / "flood_arrival_time.tif", grid, row0, rows);
  }
  std::vector<double> c(m), a(m), f(m);
  for (std::size_t k = 0; k < cells; ++k) {
    const std::size_t g = offset + k;
    bool wet = false;
    double sum = 0.0;
    for (std::size_t i = 0; i < m; ++i) {  // member order: the sum rounds the same on every run
      const float d = depth[i][k];
      const bool member_wet = d != io::kNodata;
      wet = wet || member_wet;
      c[i] = conc[i][k] != io::kNodata ? conc[i][k] : 0.0;
      a[i] = arrival[i][k] != io::kNodata ? arrival[i][k] : kInf;
      f[i] = flood[i][k] != io::kNodata ? flood[i][k] : kInf;
      sum += c[i];
      for (std::size_t t = 0; t < plan.depth_thresholds.size(); ++t)
        maps.depth_counts[t][g] += member_wet && d > plan.depth_thresholds[t];
      for (std::size_t t = 0; t < plan.concentration_thresholds.size(); ++t)
        maps.conc_counts[t][g] += c[i] > plan.concentration_thresholds[t];
    }
    maps.wet_any[g] = wet;
    maps.sum_max_conc[g] = sum;
    if (!wet) continue;
    std::sort(c.begin(), c.end());
    std::sort(a.begin(), a.end());
    std::sort(f.begin(), f.end());
    for (int q = 0; q < 3; ++q) {
      maps.conc_q[q][g] = to_cell(quantile_sorted(c, kQuantiles[q]));
      maps.arrival_q[q][g] = to_cell(quantile_sorted(a, kQuantiles[q]));
      maps.flood_q[q][g] = to_cell(quantile_sorted(f, kQuantiles[q]));
    }
  }
}

void write_map(const fs::path& dir, const std::string& name, const terrain::GeoReference& grid,
               std::vector<float> values, const io::RasterMeta& meta, io::ColourRamp ramp, double lo, double hi,
               ReductionResult& result) {
  io::RasterGrid r;
  r.geo = grid;
  r.values = std::move(values);
  const fs::path path = dir / (name + ".tif");
  io::write_geotiff(path, r, meta);
  if (hi < 0.0) hi = io::value_range(r).second;
  io::write_qml(path, ramp, lo, hi > lo ? hi : lo + 1.0);
  result.files.push_back(name + ".tif");
}

ProbabilityMap probability_map(const std::string& field, double threshold, const std::vector<std::uint32_t>& counts,
                               const Maps& maps, const terrain::GeoReference& grid, std::size_t m,
                               std::vector<float>& p) {
  ProbabilityMap pm;
  pm.field = field;
  pm.threshold = threshold;
  pm.file = "p_" + field + "_gt_" + text::format_number(threshold, 6) + ".tif";
  p.assign(counts.size(), io::kNodata);
  std::uint32_t best = 0;
  std::size_t best_k = 0;
  for (std::size_t k = 0; k < counts.size(); ++k) {
    if (!maps.wet_any[k]) continue;
    p[k] = static_cast<float>(static_cast<double>(counts[k]) / static_cast<double>(m));
    if (counts[k] > best) best = counts[k], best_k = k;
  }
  pm.max_p = static_cast<double>(best) / static_cast<double>(m);
  pm.standard_error = std::sqrt(pm.max_p * (1.0 - pm.max_p) / static_cast<double>(m));
  if (best > 0) {
    pm.col = static_cast<int>(best_k % static_cast<std::size_t>(grid.width));
    pm.row = static_cast<int>(best_k / static_cast<std::size_t>(grid.width));
    const Vec2 c = grid.cell_centre_map(pm.col, pm.row);
    pm.x = c.x();
    pm.y = c.y();
  }
  return pm;
}

}  // namespace

ReductionResult reduce_members(const fs::path& dir, const std::vector<std::int64_t>& done, const EnsemblePlan& plan,
                               std::size_t memory_bytes) {
  if (done.empty()) throw NumericalError("no ensemble member completed; nothing to reduce (see members.csv)");
  const terrain::GeoReference grid = io::read_raster_grid(member_dir(dir, done.front()) / "max_depth.tif");
  const std::size_t cells = static_cast<std::size_t>(grid.width) * static_cast<std::size_t>(grid.height);
  Maps maps;
  maps.depth_counts.assign(plan.depth_thresholds.size(), std::vector<std::uint32_t>(cells, 0));
  maps.conc_counts.assign(plan.concentration_thresholds.size(), std::vector<std::uint32_t>(cells, 0));
  maps.wet_any.assign(cells, 0);
  maps.sum_max_conc.assign(cells, 0.0);
  for (int q = 0; q < 3; ++q) {
    maps.conc_q[q].assign(cells, io::kNodata);
    maps.arrival_q[q].assign(cells, io::kNodata);
    maps.flood_q[q].assign(cells, io::kNodata);
  }
  // Four float envelopes of every member per row of a block.
  const std::size_t row_bytes = static_cast<std::size_t>(grid.width) * done.size() * 4 * sizeof(float);
  const int rows_per_block =
      static_cast<int>(std::clamp<std::size_t>(memory_bytes / std::max<std::size_t>(row_bytes, 1), 1,
                                               static_cast<std::size_t>(grid.height)));
  for (int row0 = 0; row0 < grid.height; row0 += rows_per_block)
    reduce_block(dir, done, plan, grid, row0, std::min(rows_per_block, grid.height - row0), maps);

  ReductionResult result;
  result.members = static_cast<std::int64_t>(done.size());
  result.rows_per_block = rows_per_block;
  const std::size_t m = done.size();
  std::vector<float> p;
  for (std::size_t t = 0; t < plan.depth_thresholds.size(); ++t) {
    ProbabilityMap pm = probability_map("depth", plan.depth_thresholds[t], maps.depth_counts[t], maps, grid, m, p);
    write_map(dir, pm.file.substr(0, pm.file.size() - 4), grid, p,
              {"probability that the maximum depth exceeds " + text::format_number(pm.threshold) + " m", "1"},
              io::ColourRamp::kDepth, 0.0, 1.0, result);
    result.maps.push_back(pm);
  }
  for (std::size_t t = 0; t < plan.concentration_thresholds.size(); ++t) {
    ProbabilityMap pm =
        probability_map("concentration", plan.concentration_thresholds[t], maps.conc_counts[t], maps, grid, m, p);
    write_map(dir, pm.file.substr(0, pm.file.size() - 4), grid, p,
              {"probability that the maximum concentration exceeds " + text::format_number(pm.threshold) + " kg m-3",
               "1"},
              io::ColourRamp::kConcentration, 0.0, 1.0, result);
    result.maps.push_back(pm);
  }
  std::vector<float> mean(cells, io::kNodata);
  for (std::size_t k = 0; k < cells; ++k)
    if (maps.wet_any[k]) mean[k] = static_cast<float>(maps.sum_max_conc[k] / static_cast<double>(m));
  write_map(dir, "mean_max_concentration", grid, std::move(mean),
            {"ensemble mean of the maximum concentration", "kg m-3"}, io::ColourRamp::kConcentration, 0.0, -1.0, result);
  for (int q = 0; q < 3; ++q) {
    write_map(dir, std::string("max_concentration_") + kQuantileNames[q], grid, maps.conc_q[q],
              {std::string("ensemble ") + kQuantileNames[q] + " of the maximum concentration", "kg m-3"},
              io::ColourRamp::kConcentration, 0.0, -1.0, result);
    write_map(dir, std::string("arrival_time_") + kQuantileNames[q], grid, maps.arrival_q[q],
              {std::string("ensemble ") + kQuantileNames[q] + " of the pollutant arrival time", "s"},
              io::ColourRamp::kTime, 0.0, -1.0, result);
    write_map(dir, std::string("flood_arrival_time_") + kQuantileNames[q], grid, maps.flood_q[q],
              {std::string("ensemble ") + kQuantileNames[q] + " of the flood arrival time", "s"},
              io::ColourRamp::kTime, 0.0, -1.0, result);
  }
  if (reduce_gauges(dir, done)) result.files.push_back("gauges_quantiles.csv");
  return result;
}

}  // namespace sphflood::ensemble
