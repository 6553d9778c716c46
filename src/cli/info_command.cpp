// `sphflood info`: read the DEM and roughness as a run would, print what the solver will see.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sphflood/cli/commands.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/core/version.hpp"
#include "sphflood/io/dem_reader.hpp"
#include "sphflood/io/raster_writer.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/scene/sources.hpp"
#include "sphflood/setup/depression.hpp"
#include "sphflood/setup/memory_estimate.hpp"
#include "sphflood/terrain/summary.hpp"

namespace sphflood::cli {
namespace fs = std::filesystem;
using text::format_number;

namespace {

std::string crs_label(const terrain::GeoReference& geo) {
  if (geo.crs_wkt.empty()) return "none declared (local frame, metres assumed)";
  std::string label = geo.crs_name.empty() ? "unnamed CRS" : geo.crs_name;
  label += geo.epsg ? " (EPSG:" + std::to_string(*geo.epsg) + ")" : " (no EPSG code)";
  return label;
}

double degrees(double slope) { return std::atan(slope) * 180.0 / kPi; }

// Creates the output folder; refuses a path that exists as a file.
void prepare_output_dir(const fs::path& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_directory(dir, ec))
    throw InputError("output folder '" + dir.string() + "' exists and is not a folder");
  fs::create_directories(dir, ec);
  if (ec) throw InputError("cannot create output folder '" + dir.string() + "': " + ec.message());
}

// Samples the bed at every pixel centre of `grid_geo`: elevation and |grad b|.
void write_bed_rasters(const fs::path& dir, const terrain::Dem& dem,
                       const terrain::BedSampler& sampler, double resolution) {
  io::RasterGrid elevation = io::make_grid(dem.geo, resolution);
  io::RasterGrid slope = elevation;
  const auto& geo = elevation.geo;
  for (int row = 0; row < geo.height; ++row)
    for (int col = 0; col < geo.width; ++col) {
      const Vec2 p = geo.cell_centre_local(col, row);
      // Only where the DEM itself has a value: no extrapolation into nodata holes.
      const Vec2 pix = dem.geo.pixel_of_local(p);
      const int dc = static_cast<int>(std::floor(pix.x())), dr = static_cast<int>(std::floor(pix.y()));
      if (dc < 0 || dr < 0 || dc >= dem.width() || dr >= dem.height() || !dem.valid[dem.index(dc, dr)])
        continue;
      const terrain::BedSample b = sampler.sample(p);
      if (!b.inside()) continue;
      elevation.values[elevation.index(col, row)] = static_cast<float>(b.elevation);
      if (b.order >= 1) slope.values[slope.index(col, row)] = static_cast<float>(b.gradient.norm());
    }
  const fs::path ep = dir / "bed_elevation.tif", sp = dir / "bed_slope.tif";
  io::write_geotiff(ep, elevation, {"bed elevation (sphflood bed sampler)", "m"});
  const auto [e0, e1] = io::value_range(elevation);
  io::write_qml(ep, io::ColourRamp::kElevation, e0, e1);
  io::write_geotiff(sp, slope, {"bed slope |grad b| (sphflood bed sampler)", "m/m"});
  const auto [s0, s1] = io::value_range(slope);
  io::write_qml(sp, io::ColourRamp::kSlope, s0, s1);
}

// The default initial water of a run with this source and no water given: the depression
// around its centre filled to the pour level (through water.dam, as the run does), or none.
nlohmann::json source_water(const scene::Scene& sc, const terrain::Dem& dem, const scene::SourceSpec& src) {
  std::optional<setup::Segment> dam;
  if (!sc.string("water.dam").empty()) {
    double v[4];
    char tail = 0;
    if (std::sscanf(sc.string("water.dam").c_str(), "%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &tail) != 4)
      throw InputError("water.dam = \"" + sc.string("water.dam") + "\" is not \"X0,Y0,X1,Y1\"");
    dam = setup::Segment{dem.geo.to_local(Vec2(v[0], v[1])), dem.geo.to_local(Vec2(v[2], v[3]))};
  }
  const auto w = setup::fill_depression(dem, dem.geo.to_local(src.centre), dam);
  const auto& d = w.depression;
  nlohmann::json j{{"source", {src.centre.x(), src.centre.y(), src.radius}},
                   {"bed_m", d.bed},
                   {"in_depression", d.found}};
  // Water the scene gives itself wins over the default; say so rather than ask for it.
  if (std::isfinite(sc.number("water.level")))
    j["water_given"] = "water.level = " + format_number(sc.number("water.level"), 8) + " m";
  else if (!sc.string("water.depth_file").empty())
    j["water_given"] = "water.depth_file = " + sc.string("water.depth_file");
  if (d.found)
    j["depression"] = {{"level_m", d.pour_level},
                       {"pour_point", {w.pour_map.x(), w.pour_map.y()}},
                       {"volume_m3", w.fill.volume_m3},
                       {"wet_cells", w.fill.wet_cells},
                       {"wet_area_m2", static_cast<double>(w.fill.wet_cells) * dem.cell_area()},
                       {"max_depth_m", w.fill.max_depth_m}};
  if (src.spills()) {
    // The run starts dry (or with the water given) and the source brings its own liquid.
    const double volume = src.spill_volume > 0.0 ? src.spill_volume : src.spill_rate * src.spill_duration;
    nlohmann::json spill{{"kind", src.spill_volume > 0.0 ? "volume" : "rate"},
                         {"volume_m3", volume},
                         {"c0_kg_m3", src.c0},
                         {"pollutant_kg", src.c0 * volume},
                         {"disc_area_m2", kPi * src.radius * src.radius},
                         {"depth_on_disc_m", volume / (kPi * src.radius * src.radius)}};
    if (src.spill_rate > 0.0) spill["rate_m3_s"] = src.spill_rate, spill["duration_s"] = src.spill_duration;
    j["spill"] = spill;
  }
  if (d.found && !src.spills()) {
    // The same estimate a run makes before it allocates its particles.
    const double spacing = sc.number("fluid.spacing_m") > 0.0 ? sc.number("fluid.spacing_m") : dem.geo.pixel_width();
    const double res = sc.number("output.resolution_m");
    const auto e = dem.geo.extent();
    const double grid_cells = res > 0.0 ? std::ceil((e[2] - e[0]) / res) * std::ceil((e[3] - e[1]) / res)
                                        : static_cast<double>(dem.cell_count());
    const auto m = setup::estimate_memory(static_cast<double>(w.fill.wet_cells) * dem.cell_area(), spacing,
                                          grid_cells, setup::available_memory_bytes(),
                                          static_cast<double>(sc.integer("refine.max_particles")));
    j["memory_estimate"] = {{"particles", m.particles},       {"bytes", m.bytes},
                            {"available_bytes", m.available_bytes}, {"spacing_m", m.spacing_m},
                            {"fits", m.fits},                 {"fitting_spacing_m", m.fitting_spacing_m},
                            {"bytes_per_particle", setup::kBytesPerParticle},
                            {"text", setup::describe(m)}};
  }
  return j;
}

std::string source_water_text(const nlohmann::json& j) {
  std::ostringstream o;
  const auto& s = j["source"];
  o << "source         (" << format_number(s[0].get<double>(), 12) << ", " << format_number(s[1].get<double>(), 12)
    << "), bed " << format_number(j["bed_m"].get<double>(), 6) << " m\n";
  if (j.contains("water_given"))
    o << "water given    " << j["water_given"].get<std::string>() << " (a run uses it; the default below applies "
      << "only without it)\n";
  if (j.contains("spill")) {
    const auto& p = j["spill"];
    o << "initial water  the source's own liquid (a spill; the depression rule does not apply): "
      << format_number(p["volume_m3"].get<double>(), 6) << " m3";
    if (p["kind"] == "rate")
      o << " as " << format_number(p["rate_m3_s"].get<double>(), 6) << " m3/s for "
        << format_number(p["duration_s"].get<double>(), 6) << " s";
    else
      o << " at t = 0, " << format_number(p["depth_on_disc_m"].get<double>(), 4) << " m deep on the disc";
    o << ", carrying " << format_number(p["c0_kg_m3"].get<double>(), 6) << " kg/m3 ("
      << format_number(p["pollutant_kg"].get<double>(), 6) << " kg of pollutant)\n";
  } else if (j["in_depression"].get<bool>()) {
    const auto& d = j["depression"];
    o << "initial water  in a depression: filled to its pour level " << format_number(d["level_m"].get<double>(), 6)
      << " m, pour point (" << format_number(d["pour_point"][0].get<double>(), 12) << ", "
      << format_number(d["pour_point"][1].get<double>(), 12) << "), " << d["wet_cells"].get<std::size_t>()
      << " cells, " << format_number(d["volume_m3"].get<double>(), 4) << " m3, max depth "
      << format_number(d["max_depth_m"].get<double>(), 4) << " m (a run's default; --water-level overrides)\n";
    const auto& m = j["memory_estimate"];
    o << "memory         " << m["text"].get<std::string>()
      << (m["fits"].get<bool>() ? ": fits\n"
                                : "; does not fit: use a spacing of " +
                                      format_number(m["fitting_spacing_m"].get<double>(), 6) + " m or larger\n");
  } else {
    o << "initial water  none by default: the source is not in a depression (water there drains to the "
         "DEM edge or a nodata hole); without water given a run needs --water-level Z or --initial-depth FILE, "
         "or --spill-volume V or --spill-rate Q,T for a spill that brings its own liquid\n";
  }
  return o.str();
}

}  // namespace

int run_info(const InfoOptions& options) {
  // 1. Resolve the scene: defaults < scene file < flags < --set.
  scene::Scene sc;
  if (!options.scene.empty()) sc.load_file(options.scene);
  if (!options.dem.empty()) sc.set("dem.file", options.dem, "--dem");
  if (!options.roughness.empty()) sc.set("roughness", options.roughness, "--roughness");
  if (options.bed_spacing >= 0.0)
    sc.set("bed.spacing_m", format_number(options.bed_spacing, 17), "--bed-spacing");
  if (!options.out.empty()) sc.set("output.dir", options.out, "--out");
  for (const auto& a : options.assignments) sc.apply_assignment(a);
  if (sc.string("dem.file").empty())
    throw InputError("no DEM given: use --dem FILE or dem.file in the scene");

  // 2. Read and check every input before anything is written.
  io::DemReadOptions read;
  read.geographic = io::geographic_policy_from_name(sc.string("dem.geographic"));
  read.bed_spacing_m = sc.number("bed.spacing_m");
  const terrain::Dem dem = io::read_dem(sc.string("dem.file"), read);
  const terrain::Roughness roughness =
      sc.is_number("roughness") ? io::constant_roughness(sc.number("roughness"))
                                : io::read_roughness(sc.string("roughness"), dem);
  const terrain::BedParticles bed(dem, roughness, sc.number("bed.kappa"));
  const terrain::BedSampler sampler(bed, terrain::bed_operator_from_name(sc.string("bed.operator")));
  const terrain::TerrainSummary s = terrain::summarize(dem, sampler);
  const auto& geo = dem.geo;
  const auto ext = geo.extent();

  nlohmann::json j;
  j["sphflood_version"] = kVersion;
  j["dem"] = dem.source;
  j["width"] = geo.width;
  j["height"] = geo.height;
  j["pixel_size_m"] = {geo.pixel_width(), geo.pixel_height()};
  j["crs_name"] = geo.crs_name;
  j["epsg"] = geo.epsg ? nlohmann::json(*geo.epsg) : nlohmann::json(nullptr);
  j["crs_wkt"] = geo.crs_wkt;
  j["reprojection"] = dem.reprojection_note;
  j["extent"] = {{"min_x", ext[0]}, {"min_y", ext[1]}, {"max_x", ext[2]}, {"max_y", ext[3]}};
  j["local_origin"] = {geo.origin.x(), geo.origin.y()};
  j["registration"] = geo.point_registered ? "point" : "area";
  j["elevation_m"] = {{"min", s.min_elevation}, {"max", s.max_elevation}};
  j["cells"] = s.cells;
  j["valid_cells"] = s.valid_cells;
  j["nodata_fraction"] = s.nodata_fraction;
  j["valid_area_m2"] = s.valid_area_m2;
  j["roughness"] = {{"source", roughness.source}, {"min", s.min_manning}, {"max", s.max_manning}};
  j["bed"] = {{"kappa", bed.kappa()}, {"smoothing_length_m", bed.smoothing_length()},
              {"operator", terrain::to_string(sampler.op())}};
  j["slope_m_per_m"] = {{"mean", s.slope.mean}, {"median", s.slope.median},
                        {"p95", s.slope.p95}, {"max", s.slope.max}, {"samples", s.slope.samples}};
  // The source whose default initial water to report: the first --source, else the scene's first disc.
  std::vector<scene::SourceSpec> sources;
  for (const auto& text : options.sources) sources.push_back(scene::parse_source_flag(text));
  scene::apply_spill_flags(sources, options.spill_volume, options.spill_rate);
  if (sources.empty() && !options.scene.empty())
    for (auto& spec : scene::load_sources(options.scene))
      if (spec.shape == scene::SourceShape::kDisc) sources.push_back(std::move(spec));
  if (!sources.empty()) j["source_water"] = source_water(sc, dem, sources.front());

  if (!options.out.empty() || sc.origin("output.dir") != "default") {
    const fs::path dir = sc.string("output.dir");
    prepare_output_dir(dir);
    write_bed_rasters(dir, dem, sampler, sc.number("output.resolution_m"));
    const fs::path info_path = dir / "info.json";
    {
      std::ofstream out(dir / ".info.json.partial");
      out << j.dump(2) << '\n';
    }
    fs::rename(dir / ".info.json.partial", info_path);
    sc.write_resolved(dir / "scene_resolved.toml",
                      std::string("resolved scene written by sphflood ") + kVersion + " (info)");
    log::info("wrote bed_elevation.tif, bed_slope.tif (with .qml styles), info.json and "
              "scene_resolved.toml to " + dir.string());
  }

  if (options.json) {
    std::cout << j.dump(2) << '\n';
    return 0;
  }
  std::ostringstream o;
  const double w_m = ext[2] - ext[0], h_m = ext[3] - ext[1];
  o << "DEM            " << dem.source << '\n'
    << "size           " << geo.width << " x " << geo.height << " cells, " << format_number(geo.pixel_width())
    << " x " << format_number(geo.pixel_height()) << " m\n"
    << "CRS            " << crs_label(geo) << '\n';
  if (!dem.reprojection_note.empty()) o << "reprojection   " << dem.reprojection_note << '\n';
  o << "extent         x " << format_number(ext[0], 12) << " .. " << format_number(ext[2], 12) << ", y "
    << format_number(ext[1], 12) << " .. " << format_number(ext[3], 12) << "  (" << format_number(w_m, 8)
    << " x " << format_number(h_m, 8) << " m)\n"
    << "local origin   " << format_number(geo.origin.x(), 12) << ", " << format_number(geo.origin.y(), 12) << '\n'
    << "registration   " << (geo.point_registered ? "point" : "area")
    << " (pixel centres at corner + half a cell)\n"
    << "elevation      " << format_number(s.min_elevation, 7) << " .. " << format_number(s.max_elevation, 7) << " m\n"
    << "nodata         " << format_number(100.0 * s.nodata_fraction, 4) << " % of cells ("
    << (s.cells - s.valid_cells) << " of " << s.cells << ")\n"
    << "valid area     " << format_number(s.valid_area_m2 / 1e6, 6) << " km2\n"
    << "roughness      " << roughness.source << " (n " << format_number(s.min_manning, 4) << " .. "
    << format_number(s.max_manning, 4) << ")\n"
    << "bed particles  " << bed.count() << ", kappa_b " << format_number(bed.kappa()) << ", h_b "
    << format_number(bed.smoothing_length(), 6) << " m, operator " << terrain::to_string(sampler.op()) << '\n'
    << "bed slope      mean " << format_number(s.slope.mean, 3) << ", median "
    << format_number(s.slope.median, 3) << ", p95 " << format_number(s.slope.p95, 3) << ", max "
    << format_number(s.slope.max, 3) << " m/m (max " << format_number(degrees(s.slope.max), 3)
    << " deg)\n";
  if (j.contains("source_water")) o << source_water_text(j["source_water"]);
  std::cout << o.str();
  return 0;
}

int run_schema() {
  std::cout << scene::schema_markdown();
  return 0;
}

}  // namespace sphflood::cli
