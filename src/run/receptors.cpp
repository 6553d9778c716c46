// Receptors: placement on the DEM and the output grid, per-step sampling, threshold passages,
// receptors.json / receptors.csv, console lines and checkpoint state.
#include "sphflood/run/receptors.hpp"

#include "output_files.hpp"

#include <cmath>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/transport/sources.hpp"

namespace sphflood::run {

namespace fs = std::filesystem;
using text::format_number;

namespace {

// Whether the local point lies in a valid (not nodata) DEM cell.
bool on_valid_cell(const terrain::Dem& dem, Vec2 local) {
  const Vec2 pix = dem.geo.pixel_of_local(local);
  const int c = static_cast<int>(std::floor(pix.x())), r = static_cast<int>(std::floor(pix.y()));
  return c >= 0 && r >= 0 && c < dem.width() && r < dem.height() && dem.valid[dem.index(c, r)];
}

// The output cells of an area on valid DEM cells: those whose centres lie inside, or the one cell
// holding `centre` when no centre does.
std::vector<std::size_t> cells_inside(const transport::Region& area, Vec2 centre, const terrain::Dem& dem,
                                      const terrain::GeoReference& grid) {
  std::vector<std::size_t> cells;
  const auto [x0, y0, x1, y1] = area.bounds();
  const Vec2 a = grid.pixel_of_local(Vec2(x0, y0)), b = grid.pixel_of_local(Vec2(x1, y1));
  const int c0 = std::max(0, static_cast<int>(std::floor(std::min(a.x(), b.x())))),
            c1 = std::min(grid.width - 1, static_cast<int>(std::floor(std::max(a.x(), b.x())))),
            r0 = std::max(0, static_cast<int>(std::floor(std::min(a.y(), b.y())))),
            r1 = std::min(grid.height - 1, static_cast<int>(std::floor(std::max(a.y(), b.y()))));
  for (int row = r0; row <= r1; ++row)
    for (int col = c0; col <= c1; ++col) {
      const Vec2 p = grid.cell_centre_local(col, row);
      if (area.contains(p) && on_valid_cell(dem, p)) cells.push_back(static_cast<std::size_t>(row) * grid.width + col);
    }
  if (cells.empty() && on_valid_cell(dem, centre)) {
    const Vec2 pix = grid.pixel_of_local(centre);
    const int col = static_cast<int>(std::floor(pix.x())), row = static_cast<int>(std::floor(pix.y()));
    if (col >= 0 && row >= 0 && col < grid.width && row < grid.height)
      cells.push_back(static_cast<std::size_t>(row) * grid.width + col);
  }
  return cells;
}

const char* shape_name(scene::ReceptorShape s) {
  switch (s) {
    case scene::ReceptorShape::kPoint: return "point";
    case scene::ReceptorShape::kDisc: return "disc";
    case scene::ReceptorShape::kPolygon: return "polygon";
  }
  return "point";
}

// A time or a value for JSON: null when NaN (never).
nlohmann::json or_null(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }

}  // namespace

// ---------------------------------------------------------------------------------------------
void Exceedance::add(double c, double t) {
  const bool now_above = c >= threshold_;
  if (!std::isnan(last_t_)) {  // an interval (t_(k-1), t_k] to integrate
    const double dt = t - last_t_;
    dose_ += 0.5 * (last_c_ + c) * dt;
    if (last_c_ >= threshold_) duration_ += dt;
  }
  const bool was_above = last_c_ >= threshold_;  // false for the first sample (NaN)
  if (now_above && !was_above) {
    if (!reached()) first_above_ = t;
    back_below_ = kNaN;
    ++episodes_;
  }
  if (!now_above && was_above) back_below_ = t;
  if (!(c <= peak_)) {  // NaN compares false: the first sample sets the peak
    peak_ = c;
    peak_time_ = t;
  }
  last_c_ = c;
  last_t_ = t;
}

std::vector<double> Exceedance::state() const {
  return {first_above_, back_below_, peak_, peak_time_, duration_, dose_, last_c_, last_t_,
          static_cast<double>(episodes_)};
}

void Exceedance::set_state(const std::vector<double>& s) {
  first_above_ = s.at(0);
  back_below_ = s.at(1);
  peak_ = s.at(2);
  peak_time_ = s.at(3);
  duration_ = s.at(4);
  dose_ = s.at(5);
  last_c_ = s.at(6);
  last_t_ = s.at(7);
  episodes_ = static_cast<int>(s.at(8));
}

// ---------------------------------------------------------------------------------------------
ReceptorMonitor::ReceptorMonitor(std::vector<scene::ReceptorSpec> specs, const terrain::Dem& dem,
                                 const terrain::GeoReference& grid, const terrain::BedSampler& bed, double dry_depth)
    : species_{scene::kDefaultSpecies}, dry_depth_(dry_depth) {
  for (auto& spec : specs) {
    Placed p;
    const std::string where = spec.origin + ": receptor '" + spec.name + "'";
    if (spec.shape == scene::ReceptorShape::kPoint) {
      p.local = dem.geo.to_local(spec.centre);
      if (!on_valid_cell(dem, p.local))
        throw InputError(where + " at (" + format_number(spec.centre.x(), 12) + ", " +
                         format_number(spec.centre.y(), 12) +
                         ") lies outside the DEM or on a nodata cell; give map coordinates in the DEM's CRS");
      const auto b = bed.sample(p.local);
      p.bed = b.inside() ? b.elevation : std::numeric_limits<double>::quiet_NaN();
      any_point_ = true;
    } else {
      Vec2 centre = dem.geo.to_local(spec.centre);
      transport::Polygon polygon;
      if (spec.shape == scene::ReceptorShape::kPolygon) {
        centre = Vec2(0.0, 0.0);
        for (const Vec2& v : spec.polygon) {
          polygon.vertices.push_back(dem.geo.to_local(v));
          centre += polygon.vertices.back() / static_cast<double>(spec.polygon.size());
        }
      }
      const transport::Region area = spec.shape == scene::ReceptorShape::kDisc
                                         ? transport::Region(transport::Disc{centre, spec.radius})
                                         : transport::Region(polygon);
      p.cells = cells_inside(area, centre, dem, grid);
      if (p.cells.empty())
        throw InputError(where + " covers no valid DEM cell of the output grid; give map coordinates in the DEM's CRS");
    }
    p.spec = std::move(spec);
    passages_.push_back({Exceedance(p.spec.threshold)});
    receptors_.push_back(std::move(p));
  }
}

double ReceptorMonitor::concentration(std::size_t k, const io::GridSampler& grid, const io::ParticleFields& p) {
  const Placed& r = receptors_[k];
  if (r.cells.empty()) {
    bins_.candidates(r.local, near_);
    const io::PointSample s = io::sample_point(p, near_, r.local, r.bed, dry_depth_);
    return s.wet ? s.conc : 0.0;
  }
  double c = 0.0;
  for (const std::size_t cell : r.cells)
    if (grid.wet(cell)) c = std::max(c, grid.conc(cell));
  return c;
}

void ReceptorMonitor::track(const io::GridSampler& grid, const io::ParticleFields& p, double t) {
  if (receptors_.empty()) return;
  if (any_point_) bins_.build(p);
  for (std::size_t k = 0; k < receptors_.size(); ++k) passages_[k][0].add(concentration(k, grid, p), t);
}

nlohmann::json ReceptorMonitor::results() const {
  nlohmann::json list = nlohmann::json::array();
  for (std::size_t k = 0; k < receptors_.size(); ++k) {
    const Placed& r = receptors_[k];
    nlohmann::json e{{"name", r.spec.name}, {"shape", shape_name(r.spec.shape)}};
    if (r.spec.shape == scene::ReceptorShape::kPolygon) {
      nlohmann::json vertices = nlohmann::json::array();
      for (const Vec2& v : r.spec.polygon) vertices.push_back({v.x(), v.y()});
      e["polygon"] = vertices;
    } else {
      e["x"] = r.spec.centre.x();
      e["y"] = r.spec.centre.y();
      if (r.spec.shape == scene::ReceptorShape::kDisc) e["radius_m"] = r.spec.radius;
    }
    e["concentration"] = r.cells.empty() ? "at the point" : "maximum over the wet output cells inside";
    if (!r.cells.empty()) e["output_cells"] = r.cells.size();
    nlohmann::json species = nlohmann::json::object();
    for (std::size_t s = 0; s < species_.size(); ++s) {
      const Exceedance& x = passages_[k][s];
      species[species_[s]] = {{"threshold_kg_m3", x.threshold()},
                              {"reached", x.reached()},
                              {"first_above_s", or_null(x.first_above())},
                              {"peak_kg_m3", or_null(x.peak())},
                              {"peak_time_s", or_null(x.peak_time())},
                              {"back_below_s", or_null(x.back_below())},
                              {"above_at_end", x.above()},
                              {"duration_above_s", x.duration()},
                              {"episodes_above", x.episodes()},
                              {"dose_kg_s_m3", x.dose()}};
    }
    e["species"] = species;
    list.push_back(e);
  }
  return list;
}

void ReceptorMonitor::write_json(const fs::path& path) const {
  const nlohmann::json j{{"units", {{"time", "s"}, {"concentration", "kg m-3"}, {"dose", "kg s m-3"}}},
                         {"receptors", results()}};
  detail::write_text_atomic(path, j.dump(2) + "\n");
}

void ReceptorMonitor::write_csv(const fs::path& path) const {
  std::ostringstream out;
  const auto num = [](double v) { return std::isnan(v) ? std::string() : format_number(v, 10); };
  out << "# per receptor and species: times in s, concentrations in kg/m3, dose in kg s/m3 (empty: never)\n";
  out << "receptor,species,shape,threshold_kg_m3,reached,first_above_s,peak_kg_m3,peak_time_s,back_below_s,"
         "duration_above_s,dose_kg_s_m3\n";
  for (std::size_t k = 0; k < receptors_.size(); ++k)
    for (std::size_t s = 0; s < species_.size(); ++s) {
      const Exceedance& x = passages_[k][s];
      out << receptors_[k].spec.name << ',' << species_[s] << ',' << shape_name(receptors_[k].spec.shape) << ','
          << num(x.threshold()) << ',' << (x.reached() ? "true" : "false") << ',' << num(x.first_above()) << ','
          << num(x.peak()) << ',' << num(x.peak_time()) << ',' << num(x.back_below()) << ','
          << num(x.duration()) << ',' << num(x.dose()) << '\n';
    }
  detail::write_text_atomic(path, out.str());
}

namespace {
// A polygon's area (m^2) and area centroid by the shoelace sums; the vertex mean if it has none.
std::pair<double, Vec2> area_and_centroid(const std::vector<Vec2>& v) {
  double twice_area = 0.0;
  Vec2 weighted(0.0, 0.0), mean(0.0, 0.0);
  for (std::size_t i = 0; i < v.size(); ++i) {
    const Vec2& a = v[i];
    const Vec2& b = v[(i + 1) % v.size()];
    const double cross = a.x() * b.y() - b.x() * a.y();
    twice_area += cross;
    weighted += (a + b) * cross;
    mean += a / static_cast<double>(v.size());
  }
  if (std::abs(twice_area) <= 0.0) return {0.0, mean};
  return {std::abs(twice_area) / 2.0, weighted / (3.0 * twice_area)};
}
}  // namespace

std::vector<io::ReceptorPoint> ReceptorMonitor::points() const {
  std::vector<io::ReceptorPoint> out;
  for (std::size_t k = 0; k < receptors_.size(); ++k) {
    const scene::ReceptorSpec& spec = receptors_[k].spec;
    io::ReceptorPoint p;
    p.name = spec.name;
    p.shape = shape_name(spec.shape);
    p.x = spec.centre.x(), p.y = spec.centre.y();
    if (spec.shape == scene::ReceptorShape::kDisc) p.area = M_PI * spec.radius * spec.radius;
    if (spec.shape == scene::ReceptorShape::kPolygon) {
      const auto [area, centroid] = area_and_centroid(spec.polygon);
      p.area = area;
      p.x = centroid.x(), p.y = centroid.y();
    }
    for (std::size_t s = 0; s < species_.size(); ++s) {
      const Exceedance& x = passages_[k][s];
      p.results.push_back({species_[s], x.threshold(), x.reached(), x.first_above(), x.peak(), x.peak_time(),
                           x.back_below(), x.duration(), x.dose()});
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<std::string> ReceptorMonitor::console_lines() const {
  std::vector<std::string> lines;
  for (std::size_t k = 0; k < receptors_.size(); ++k)
    for (std::size_t s = 0; s < species_.size(); ++s) {
      const Exceedance& x = passages_[k][s];
      std::string line = "receptor '" + receptors_[k].spec.name + "' (" + species_[s] + " >= " +
                         format_number(x.threshold(), 4) + " kg m-3): ";
      if (!x.reached()) {
        line += "not reached (peak " + format_number(x.peak(), 4) + " kg m-3)";
      } else {
        line += "above from t = " + format_number(x.first_above(), 8) + " s, peak " + format_number(x.peak(), 4) +
                " kg m-3 at " + format_number(x.peak_time(), 8) + " s, " +
                (x.above() ? std::string("still above at the end")
                           : "below again at " + format_number(x.back_below(), 8) + " s") +
                ", " + format_number(x.duration(), 6) + " s above";
      }
      lines.push_back(line);
    }
  return lines;
}

void ReceptorMonitor::save(StateRecord& r) const {
  std::vector<double> flat;
  for (const auto& per_species : passages_)
    for (const Exceedance& x : per_species) {
      const auto s = x.state();
      flat.insert(flat.end(), s.begin(), s.end());
    }
  r.arrays["receptors/passages"] = flat;
}

void ReceptorMonitor::restore(const StateRecord& r) {
  const std::size_t per = Exceedance(0.0).state().size();
  const auto it = r.arrays.find("receptors/passages");
  const std::size_t expected = receptors_.size() * species_.size() * per;
  if (it == r.arrays.end() ? expected > 0 : it->second.size() != expected)
    throw InputError("checkpoint: receptors/passages is missing or holds other receptors than the run's; resume "
                     "with the same [[receptor]] tables");
  if (expected == 0) return;
  std::size_t at = 0;
  for (auto& per_species : passages_)
    for (Exceedance& x : per_species) {
      x.set_state(std::vector<double>(it->second.begin() + at, it->second.begin() + at + per));
      at += per;
    }
}

}  // namespace sphflood::run
