// lab-isolated-obstacle: the UCL dam break against an isolated obstacle (Soares-Frazao and Zech
// 2007, J. Hydraulic Res. 45 (Extra Issue) 27-36, doi:10.1080/00221686.2007.9521830) run from its
// scene file through the forecast, its gauges scored against the measured depths.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../cases/case_support.hpp"
#include "envelope_cases.hpp"
#include "published_lab_models.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/run/forecast.hpp"
#include "sphflood/verify/gauge_compare.hpp"
#include "sphflood/verify/scene_cases.hpp"

namespace sphflood::verify {
namespace fs = std::filesystem;

namespace {
std::vector<std::string>& assignments_store() {
  static std::vector<std::string> list;
  return list;
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> cells;
  std::stringstream in(line);
  std::string cell;
  while (std::getline(in, cell, ',')) cells.push_back(cell);
  if (!line.empty() && line.back() == ',') cells.emplace_back();
  return cells;
}

std::size_t column_of(const std::vector<std::string>& header, const std::string& name, const fs::path& csv) {
  const auto it = std::find(header.begin(), header.end(), name);
  if (it == header.end()) throw InputError(csv.string() + ": no column '" + name + "'");
  return static_cast<std::size_t>(it - header.begin());
}

double number_or_nan(const std::string& text) {
  if (text.empty()) return std::nan("");
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  return end && *end == '\0' ? v : std::nan("");
}

// A scratch folder, removed with everything in it when the guard goes.
struct ScratchDir {
  fs::path path;
  ScratchDir() {
    std::string tmpl = (fs::temp_directory_path() / "sphflood_lab_XXXXXX").string();
    if (!mkdtemp(tmpl.data())) throw Error(ExitCode::kBadInput, "cannot create a scratch folder in " + tmpl);
    path = tmpl;
  }
  ~ScratchDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};

// The record of one spacing: the run, the scores as metrics, the targets (arrival within
// 5 %, mean gauge RMS no worse than the best published model's).
CaseRecord lab_case(double spacing) {
  const detail::Stopwatch clock;
  lab::LabOptions options;
  options.spacing = spacing;
  options.assignments = scene_assignments();
  const lab::LabRun run = lab::run_isolated_obstacle(options);
  CaseRecord rec = detail::make_record(
      "lab-isolated-obstacle", 2,
      "depth at G1-G6 against the measurements (m, absolute: E1 the mean gauge RMS, E2 the RMS over all gauges' "
      "samples, Einf the largest gauge RMS); swe.pressure = " + run.pressure,
      spacing);
  rec.particles = run.particles;
  rec.steps = run.steps;
  rec.mass_error = std::abs(run.water_residual);
  double sum = 0.0, sum_sq = 0.0, worst = 0.0;
  for (const auto& g : run.gauges) {
    sum += g.rms;
    sum_sq += g.rms * g.rms;
    worst = std::max(worst, g.rms);
    rec.metrics.emplace_back("rms_" + g.name, g.rms);
    if (std::isnan(g.arrival_error)) continue;  // G6: the reservoir, no front
    rec.metrics.emplace_back("dpeak_" + g.name, g.peak_model - g.peak_measured);
    rec.metrics.emplace_back("dtpeak_" + g.name, g.peak_time_model - g.peak_time_measured);
    rec.metrics.emplace_back("arrival_" + g.name, g.arrival_model);
    rec.metrics.emplace_back("arrival_err_" + g.name, g.arrival_error);
    // Against the published run: > 0 when this front comes later than that model's.
    const std::size_t k = static_cast<std::size_t>(std::stoi(g.name.substr(1)) - 1);
    const double published = lab::best_published_lab_model().arrival_s.at(k);
    rec.metrics.emplace_back("arrival_vs_published_" + g.name, (g.arrival_model - published) / published);
  }
  const double n = static_cast<double>(run.gauges.size());
  rec.e1 = n > 0 ? sum / n : detail::kNaN;
  rec.e2 = n > 0 ? std::sqrt(sum_sq / n) : detail::kNaN;  // every gauge has the same sample count
  rec.einf = n > 0 ? worst : detail::kNaN;
  rec.metrics.emplace_back("run_wall_s", run.wall_s);
  rec.wall_s = clock.seconds();
  detail::Checks c(rec);
  c.equal("gauges scored", n, 6.0);
  // Issue 27's target: the front at each gauge within 5 % of the measured arrival.
  for (const auto& g : run.gauges)
    if (g.name != "G6") c.at_most("arrival error at " + g.name + " (relative)", g.arrival_error, 0.05);
  const auto& best = lab::best_published_lab_model();
  rec.metrics.emplace_back("published_mean_rms", best.mean_rms_m);
  c.at_most("mean gauge RMS (m) against " + std::string(best.name) + "'s", rec.e1, best.mean_rms_m);
  c.at_most("water balance residual", rec.mass_error, 1e-9);
  c.finish();
  return rec;
}

// 0.2 m (2 740 particles) is the default and quick level: about 2 min on 2 shared cores with the
// default pressure form; 0.1 m (10 947) only with --full (about 12 min). 0.05 m would be 8 times
// 0.1 m's cost and is not listed.
void add_lab_cases(std::vector<CaseInfo>& out) {
  CaseInfo info{"lab-isolated-obstacle",
                "UCL flume dam break against an isolated obstacle (Soares-Frazao & Zech 2007), scene file, 30 s, "
                "gauges G1-G6 vs measured",
                2, {0.2, 0.1}, 0, false, lab_case};
  info.quick_spacings = 1;
  out.push_back(std::move(info));
}
}  // namespace

void register_scene_cases() {
  add_case_provider(add_lab_cases);
  add_case_provider(detail::add_envelope_cases);
}

void set_scene_assignments(std::vector<std::string> assignments) { assignments_store() = std::move(assignments); }
const std::vector<std::string>& scene_assignments() { return assignments_store(); }

namespace lab {

fs::path isolated_obstacle_dir() {
  if (const char* env = std::getenv("SPHFLOOD_LAB_DATA"); env && *env) return env;
#ifdef SPHFLOOD_LAB_DATA
  return SPHFLOOD_LAB_DATA;
#else
  return "tests/data/lab_isolated_obstacle";
#endif
}

std::vector<GaugeSeries> read_gauges_csv(const fs::path& csv) {
  std::ifstream in(csv);
  if (!in) throw InputError("cannot read " + csv.string());
  std::vector<GaugeSeries> out;
  const auto find = [&out](const std::string& name) -> GaugeSeries& {
    for (auto& g : out)
      if (g.name == name) return g;
    out.push_back({name, {}, {}, std::nan("")});
    return out.back();
  };
  std::string line;
  std::vector<std::string> header;
  bool series = false, summary = false;
  std::size_t c_time = 0, c_gauge = 0, c_depth = 0, c_arrival = 0;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    const auto cells = split_csv_line(line);
    if (!cells.empty() && cells[0] == "time_s") {  // the time-series block's header
      c_time = 0;
      c_gauge = column_of(cells, "gauge", csv);
      c_depth = column_of(cells, "depth_m", csv);
      series = true, summary = false;
      continue;
    }
    if (!cells.empty() && cells[0] == "gauge") {  // the summary block's header
      c_arrival = column_of(cells, "flood_arrival_time_s", csv);
      series = false, summary = true;
      continue;
    }
    if (series && cells.size() > std::max(c_gauge, c_depth)) {
      GaugeSeries& g = find(cells[c_gauge]);
      g.t.push_back(number_or_nan(cells[c_time]));
      g.depth.push_back(number_or_nan(cells[c_depth]));
    } else if (summary && cells.size() > c_arrival) {
      find(cells[0]).flood_arrival = number_or_nan(cells[c_arrival]);
    }
  }
  if (out.empty()) throw InputError(csv.string() + ": no gauge rows");
  return out;
}

LabRun run_isolated_obstacle(const LabOptions& options) {
  const fs::path dir = options.data_dir.empty() ? isolated_obstacle_dir() : options.data_dir;
  const fs::path scene_file = dir / "scene.toml";
  ScratchDir scratch;
  scene::Scene sc;
  sc.load_file(scene_file);
  // The case's own settings: the spacing, a fine gauge series, nothing else written that it
  // does not read (rasters on a coarse grid, no snapshots or quick looks).
  const auto set = [&sc](const std::string& key, const std::string& value) { sc.set(key, value, "verify"); };
  set("fluid.spacing_m", detail::num(options.spacing));
  set("run.duration_s", detail::num(options.duration));
  set("run.output_every_s", detail::num(kSeriesEvery));
  set("output.depth_threshold_m", detail::num(kArrivalDepth));
  set("output.particles", "false");
  set("output.quicklooks", "false");
  set("output.resolution_m", "0.5");
  for (const auto& a : options.assignments) sc.apply_assignment(a);
  sc.set("output.dir", "\"" + scratch.path.string() + "\"", "verify");

  run::ForecastRequest rq;
  rq.scene = sc;
  rq.scene_file = scene_file;
  rq.progress = false;
  rq.overwrite = true;
  run::run_forecast(rq);

  LabRun result;
  result.pressure = sc.string("swe.pressure");
  {
    std::ifstream in(scratch.path / "summary.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    result.particles = j.at("particles").at("final").get<std::size_t>();
    result.steps = j.at("steps").get<long>();
    result.water_residual = j.at("water_mass_kg").at("relative_residual").get<double>();
    result.wall_s = j.at("wall_time_s").get<double>();
  }
  for (const auto& g : read_gauges_csv(scratch.path / "gauges.csv")) {
    const fs::path measured_csv = dir / ("gauge" + g.name.substr(1) + "_depth_measured.csv");
    TimeSeries measured = read_measured_depth(measured_csv);
    const TimeSeries model{g.t, g.depth};
    GaugeScore s;
    s.name = g.name;
    const bool reservoir = g.name == "G6";
    // Downstream gauges read 0 until the front, then about 0.021 m: the zeros stand for the
    // undisturbed 0.02 m layer (README.md beside the data).
    if (!reservoir) measured = fill_leading_zeros(measured, kLayerDepth);
    s.rms = rms_difference(model, measured, 0.0, options.duration);
    const Peak pm = peak(model), pd = peak(measured);
    s.peak_model = pm.value, s.peak_time_model = pm.time;
    s.peak_measured = pd.value, s.peak_time_measured = pd.time;
    s.arrival_model = reservoir ? std::nan("") : g.flood_arrival;
    s.arrival_measured = reservoir ? std::nan("") : first_crossing(measured, kArrivalDepth);
    s.arrival_error = relative_arrival_error(s.arrival_model, s.arrival_measured);
    result.gauges.push_back(s);
  }
  return result;
}

}  // namespace lab
}  // namespace sphflood::verify
