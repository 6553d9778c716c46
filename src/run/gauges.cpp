// Gauges: parsing, per-step tracking, output-time rows, CSV and checkpoint state.
#include "sphflood/run/gauges.hpp"

#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/io/gauge_geopackage.hpp"

namespace sphflood::run {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr std::ptrdiff_t kParallelGauges = 64;  // fewer: a thread team costs more than their sums

std::string trim(std::string s) {
  const auto a = s.find_first_not_of(" \t\r\n"), b = s.find_last_not_of(" \t\r\n");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) out.push_back(trim(item));
  return out;
}

bool parse_number(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(v);
}

Gauge make_gauge(const std::vector<std::string>& parts, const std::string& where, const terrain::Dem& dem) {
  double x = 0, y = 0;
  if (parts.size() != 3 || parts[0].empty() || !parse_number(parts[1], x) || !parse_number(parts[2], y))
    throw InputError(where + ": a gauge is NAME,X,Y with X and Y in the DEM's map units");
  Gauge g{parts[0], Vec2(x, y), dem.geo.to_local(Vec2(x, y))};
  const Vec2 pix = dem.geo.pixel_of_local(g.local);
  const int c = static_cast<int>(std::floor(pix.x())), r = static_cast<int>(std::floor(pix.y()));
  if (c < 0 || r < 0 || c >= dem.width() || r >= dem.height())
    throw InputError(where + ": gauge '" + g.name + "' at (" + text::format_number(x, 12) + ", " +
                     text::format_number(y, 12) + ") lies outside the DEM");
  if (!dem.valid[dem.index(c, r)])
    throw InputError(where + ": gauge '" + g.name + "' lies on a nodata cell of the DEM");
  return g;
}
}  // namespace

std::vector<Gauge> parse_gauges(const std::string& list, const std::filesystem::path& csv,
                                const terrain::Dem& dem) {
  std::vector<Gauge> out;
  if (!trim(list).empty())
    for (const auto& entry : split(list, ';'))
      if (!entry.empty()) out.push_back(make_gauge(split(entry, ','), "gauge \"" + entry + "\"", dem));
  if (!csv.empty()) {
    std::ifstream in(csv);
    if (!in) throw InputError("cannot read the gauges file '" + csv.string() + "'");
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
      ++number;
      line = trim(line);
      if (line.empty() || line[0] == '#') continue;
      const auto parts = split(line, ',');
      double v = 0;
      if (number == 1 && parts.size() == 3 && !parse_number(parts[1], v)) continue;  // header
      out.push_back(make_gauge(parts, csv.string() + ":" + std::to_string(number), dem));
    }
  }
  std::set<std::string> names;
  for (const auto& g : out)
    if (!names.insert(g.name).second) throw InputError("two gauges are named '" + g.name + "'");
  return out;
}

GaugeRecorder::GaugeRecorder(std::vector<Gauge> gauges, const terrain::BedSampler& bed, double dry_depth,
                             double arrival_conc, double flood_depth)
    : gauges_(std::move(gauges)),
      dry_depth_(dry_depth),
      arrival_conc_(arrival_conc),
      flood_depth_(flood_depth),
      rows_(gauges_.size()),
      max_level_(gauges_.size(), kNaN),
      max_conc_(gauges_.size(), kNaN),
      arrival_(gauges_.size(), kNaN),
      flood_arrival_(gauges_.size(), kNaN) {
  for (const auto& g : gauges_) {
    const auto s = bed.sample(g.local);
    bed_.push_back(s.inside() ? s.elevation : kNaN);
  }
}

void GaugeRecorder::set_species(std::vector<std::string> names) {
  species_ = std::move(names);
  species_samples_.assign(gauges_.size() * species_.size(), 0.0);
  species_max_.assign(gauges_.size() * species_.size(), kNaN);
  species_rows_.assign(gauges_.size(), {});
}

// Every gauge from the particles in the bins around it (built once per call), in parallel: a
// gauge's sums run over its particles in ascending index, so the bits are those of a sweep
// over all particles, for any thread count.
void GaugeRecorder::sample_all(const io::ParticleFields& p) {
  samples_.resize(gauges_.size());
  if (gauges_.empty()) return;
  bins_.build(p);
  const auto count = static_cast<std::ptrdiff_t>(gauges_.size());
#pragma omp parallel if (count >= kParallelGauges)
  {
    std::vector<std::uint32_t> near;
#pragma omp for schedule(static)
    for (std::ptrdiff_t k = 0; k < count; ++k) {
      bins_.candidates(gauges_[k].local, near);
      samples_[k] = io::sample_point(p, near, gauges_[k].local, bed_[k], dry_depth_);
      // Species 1, 2, ...: the same sample with their C (the same particles, the same weights).
      if (species_.empty()) continue;
      io::ParticleFields q = p;
      for (std::size_t s = 0; s < species_.size(); ++s) {
        q.conc = p.species[s];
        const io::PointSample c = io::sample_point(q, near, gauges_[k].local, bed_[k], dry_depth_);
        species_samples_[static_cast<std::size_t>(k) * species_.size() + s] = c.wet ? c.conc : 0.0;
      }
    }
  }
}

void GaugeRecorder::track(const io::ParticleFields& p, double t) {
  sample_all(p);
  for (std::size_t k = 0; k < gauges_.size(); ++k) {
    const io::PointSample& s = samples_[k];
    if (!s.wet) continue;
    if (!(bed_[k] + s.depth <= max_level_[k])) max_level_[k] = bed_[k] + s.depth;
    if (!(s.conc <= max_conc_[k])) max_conc_[k] = s.conc;
    if (std::isnan(arrival_[k]) && s.conc >= arrival_conc_) arrival_[k] = t;
    if (std::isnan(flood_arrival_[k]) && s.depth >= flood_depth_) flood_arrival_[k] = t;
    for (std::size_t q = k * species_.size(); q < (k + 1) * species_.size(); ++q)
      if (!(species_samples_[q] <= species_max_[q])) species_max_[q] = species_samples_[q];
  }
}

void GaugeRecorder::record(const io::ParticleFields& p, double t) {
  sample_all(p);
  for (std::size_t k = 0; k < gauges_.size(); ++k) {
    const io::PointSample& s = samples_[k];
    rows_[k].push_back({t, s.wet ? s.depth : 0.0, s.speed, s.conc, s.wet});
    for (std::size_t q = k * species_.size(); q < (k + 1) * species_.size(); ++q)
      species_rows_[k].push_back(species_samples_[q]);
  }
}

void GaugeRecorder::write_csv(const std::filesystem::path& path) const {
  const auto tmp = path.parent_path() / ("." + path.filename().string() + ".partial");
  {
    std::ofstream out(tmp);
    if (!out) throw Error(ExitCode::kBadInput, "cannot write " + tmp.string());
    const auto num = [](double v) { return std::isnan(v) ? std::string() : text::format_number(v, 10); };
    out << "# time series: depth m, speed m/s, concentration kg/m3 (empty when dry)\n";
    const std::size_t ns = species_.size();
    out << "time_s,gauge,x,y,depth_m,speed_m_s,concentration_kg_m3";
    for (const auto& name : species_) out << ",concentration_" << name << "_kg_m3";
    out << '\n';
    for (std::size_t k = 0; k < gauges_.size(); ++k)
      for (std::size_t i = 0; i < rows_[k].size(); ++i) {
        const Row& r = rows_[k][i];
        out << num(r.t) << ',' << gauges_[k].name << ',' << num(gauges_[k].map.x()) << ','
            << num(gauges_[k].map.y()) << ',' << num(r.depth) << ',' << (r.wet ? num(r.speed) : "") << ','
            << (r.wet ? num(r.conc) : "");
        for (std::size_t q = 0; q < ns; ++q) out << ',' << (r.wet ? num(species_rows_[k][i * ns + q]) : "");
        out << '\n';
      }
    out << "\n# summary per gauge (empty: never reached)\n";
    out << "gauge,x,y,bed_m,max_level_m,max_concentration_kg_m3,arrival_time_s,flood_arrival_time_s";
    for (const auto& name : species_) out << ",max_concentration_" << name << "_kg_m3";
    out << '\n';
    for (std::size_t k = 0; k < gauges_.size(); ++k) {
      out << gauges_[k].name << ',' << num(gauges_[k].map.x()) << ',' << num(gauges_[k].map.y()) << ','
          << num(bed_[k]) << ',' << num(max_level_[k]) << ',' << num(max_conc_[k]) << ',' << num(arrival_[k])
          << ',' << num(flood_arrival_[k]);
      for (std::size_t q = 0; q < ns; ++q) out << ',' << num(species_max_[k * ns + q]);
      out << '\n';
    }
  }
  std::filesystem::rename(tmp, path);
}

void GaugeRecorder::write_geopackage(const std::filesystem::path& path, const std::string& crs_wkt) const {
  std::vector<io::GaugePoint> points;
  for (std::size_t k = 0; k < gauges_.size(); ++k) {
    io::GaugePoint p{gauges_[k].name, gauges_[k].map.x(), gauges_[k].map.y(), bed_[k], max_level_[k],
                     max_conc_[k],    arrival_[k],        flood_arrival_[k],  {},            {}};
    const std::size_t ns = species_.size();
    for (std::size_t i = 0; i < rows_[k].size(); ++i) {
      const Row& r = rows_[k][i];
      io::GaugeSeriesRow row{r.t, r.wet, r.depth, r.speed, r.conc, {}};
      for (std::size_t q = 0; q < ns; ++q) row.species_conc.push_back(species_rows_[k][i * ns + q]);
      p.rows.push_back(std::move(row));
    }
    for (std::size_t q = 0; q < ns; ++q) p.species_max.push_back(species_max_[k * ns + q]);
    points.push_back(std::move(p));
  }
  io::write_gauge_geopackage(path, crs_wkt, points, species_);
}

void GaugeRecorder::save(StateRecord& r) const {
  r.arrays["gauges/max_level"] = max_level_;
  r.arrays["gauges/max_conc"] = max_conc_;
  r.arrays["gauges/arrival"] = arrival_;
  r.arrays["gauges/flood_arrival"] = flood_arrival_;
  for (std::size_t k = 0; k < gauges_.size(); ++k) {
    std::vector<double> flat;
    for (const auto& row : rows_[k]) flat.insert(flat.end(), {row.t, row.depth, row.speed, row.conc, row.wet ? 1.0 : 0.0});
    r.arrays["gauges/rows/" + std::to_string(k)] = flat;
    if (!species_.empty()) r.arrays["gauges/species_rows/" + std::to_string(k)] = species_rows_[k];
  }
  if (!species_.empty()) r.arrays["gauges/species_max"] = species_max_;
}

void GaugeRecorder::restore(const StateRecord& r) {
  const auto get = [&](const std::string& key) -> const std::vector<double>& {
    const auto it = r.arrays.find(key);
    if (it == r.arrays.end()) throw InputError("checkpoint: " + key + " is missing; resume with the same gauges");
    return it->second;
  };
  max_level_ = get("gauges/max_level");
  max_conc_ = get("gauges/max_conc");
  arrival_ = get("gauges/arrival");
  flood_arrival_ = get("gauges/flood_arrival");
  if (max_level_.size() != gauges_.size()) throw InputError("checkpoint: the gauges differ from the run's");
  for (std::size_t k = 0; k < gauges_.size(); ++k) {
    const auto& flat = get("gauges/rows/" + std::to_string(k));
    rows_[k].clear();
    for (std::size_t i = 0; i + 4 < flat.size(); i += 5)
      rows_[k].push_back({flat[i], flat[i + 1], flat[i + 2], flat[i + 3], flat[i + 4] != 0.0});
    if (!species_.empty()) species_rows_[k] = r.array("gauges/species_rows/" + std::to_string(k), rows_[k].size() * species_.size());
  }
  if (!species_.empty()) species_max_ = r.array("gauges/species_max", species_max_.size());
}

}  // namespace sphflood::run
