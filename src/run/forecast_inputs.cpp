// Reading and checking the inputs of a forecast (forecast_inputs.hpp).
#include "forecast_inputs.hpp"

#include <omp.h>
#include <unistd.h>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include "sphflood/boundaries/dem_walls.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/parallel_jobs.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/core/utc_time.hpp"
#include "sphflood/core/version.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/io/depth_reader.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/io/dem_reader.hpp"
#include "sphflood/io/envelopes.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/io/netcdf_stack.hpp"
#include "sphflood/io/particle_snapshot.hpp"
#include "sphflood/io/quicklook.hpp"
#include "sphflood/io/time_tag.hpp"
#include "sphflood/io/raster_writer.hpp"
#include "sphflood/io/source_mask.hpp"
#include "sphflood/io/state_file.hpp"
#include "sphflood/run/gauges.hpp"
#include "sphflood/run/progress.hpp"
#include "sphflood/scene/open_boundaries.hpp"
#include "sphflood/scene/refine_zones.hpp"
#include "sphflood/scene/solver_settings.hpp"
#include "sphflood/setup/depression.hpp"
#include "sphflood/setup/initial_water.hpp"
#include "sphflood/setup/memory_estimate.hpp"
#include "sphflood/setup/seeding.hpp"

namespace sphflood::run::detail {
namespace fs = std::filesystem;
using text::format_number;

bool inside_valid_cell(const terrain::Dem& dem, Vec2 local) {
  const Vec2 pix = dem.geo.pixel_of_local(local);
  const int c = static_cast<int>(std::floor(pix.x())), r = static_cast<int>(std::floor(pix.y()));
  return c >= 0 && r >= 0 && c < dem.width() && r < dem.height() && dem.valid[dem.index(c, r)];
}

namespace {

// ---------------------------------------------------------------------------------------------
// Parsing helpers for the text keys.

std::vector<double> numbers_in(const std::string& text, std::size_t count, const std::string& key,
                               const std::string& form) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    char* end = nullptr;
    const double x = std::strtod(item.c_str(), &end);
    while (end && *end == ' ') ++end;
    if (item.empty() || !end || *end != '\0' || !std::isfinite(x))
      throw InputError(key + " = \"" + text + "\" is not " + form + " (numbers in the DEM's map units)");
    v.push_back(x);
  }
  if (v.size() != count) throw InputError(key + " = \"" + text + "\" is not " + form);
  return v;
}


// The hazard classes' limits from the hazard.* keys; InputError when a limit of a class lies
// below the same limit of the class before it (the classes must nest, H1 inside H2 ... H5).
io::HazardCurves hazard_curves(const scene::Scene& sc) {
  io::HazardCurves curves;
  const char* names[] = {"dv_m2_s", "depth_m", "speed_m_s"};
  for (std::size_t k = 0; k < curves.limits.size(); ++k) {
    const std::string h = "hazard.h" + std::to_string(k + 1) + "_";
    curves.limits[k] = {sc.number(h + names[0]), sc.number(h + names[1]), sc.number(h + names[2])};
    if (k == 0) continue;
    const io::HazardLimit &a = curves.limits[k - 1], &b = curves.limits[k];
    const double lower[] = {a.depth_velocity, a.depth, a.speed}, upper[] = {b.depth_velocity, b.depth, b.speed};
    for (int q = 0; q < 3; ++q)
      if (upper[q] < lower[q])
        throw InputError(h + names[q] + " = " + format_number(upper[q]) + " is below hazard.h" + std::to_string(k) +
                         "_" + names[q] + " = " + format_number(lower[q]) +
                         ": each hazard class must contain the one before it; raise it or lower the other");
  }
  return curves;
}

// The dam segment of water.dam (--dam) in local coordinates, if any.
std::optional<setup::Segment> dam_of(const scene::Scene& sc, const terrain::GeoReference& geo) {
  if (sc.string("water.dam").empty()) return std::nullopt;
  const auto v = numbers_in(sc.string("water.dam"), 4, "water.dam (--dam)", "\"X0,Y0,X1,Y1\"");
  return setup::Segment{geo.to_local(Vec2(v[0], v[1])), geo.to_local(Vec2(v[2], v[3]))};
}

// No water given and no inflow: fill the depression around the first disc source's centre to
// its pour level [Barnes2014], through the level fill so that a dam splits it as usual.
setup::DepressionWater fill_source_depression(const scene::Scene& sc, const terrain::Dem& dem,
                                              const scene::SourceSpec& source) {
  const auto& geo = dem.geo;
  setup::DepressionWater out = setup::fill_depression(dem, geo.to_local(source.centre), dam_of(sc, geo));
  const setup::Depression& d = out.depression;
  const std::string at = "(" + format_number(source.centre.x(), 12) + ", " + format_number(source.centre.y(), 12) + ")";
  if (!d.found)
    throw InputError("no initial water: the source centre at " + at + " (bed " + format_number(d.bed, 6) +
                     " m) is not in a depression of the DEM (water there drains to the DEM edge or a nodata hole), "
                     "so the default rule, fill the depression around the source to its pour level, has nothing to "
                     "fill; give --water-level Z (with --water-seed X,Y) or --initial-depth FILE, or, for a spill on "
                     "dry ground that brings its own liquid, --spill-volume V (m3) or --spill-rate Q,T (m3/s over T s)");
  out.water.source =
      "depression around the source at " + at + " filled to its pour level " + format_number(d.pour_level, 8) + " m";
  log::info("filled the depression around the source to " + format_number(d.pour_level, 6) +
            " m, its pour point at (" + format_number(out.pour_map.x(), 12) + ", " +
            format_number(out.pour_map.y(), 12) + "); " + format_number(out.fill.volume_m3, 4) + " m3 in " +
            std::to_string(out.fill.wet_cells) + " cells; override with --water-level or --initial-depth");
  return out;
}

// The memory the initial particles of `water` at `spacing` would need, before any is made.
setup::MemoryEstimate estimate_run_memory(const scene::Scene& sc, const terrain::Dem& dem,
                                          const setup::WaterGrid& water, double spacing, double spill_particles) {
  const double res = sc.number("output.resolution_m");
  const auto e = dem.geo.extent();
  const double grid_cells = res > 0.0 ? std::ceil((e[2] - e[0]) / res) * std::ceil((e[3] - e[1]) / res)
                                      : static_cast<double>(dem.cell_count());
  const double area = static_cast<double>(water.wet_cells()) * dem.cell_area() + spill_particles * spacing * spacing;
  return setup::estimate_memory(area, spacing, grid_cells,
                                setup::available_memory_bytes(),
                                static_cast<double>(sc.integer("refine.max_particles")));
}

// The number of particles a spill will make at `spacing`, from its geometry alone (before any
// slot is laid out): one per lattice point of the disc, and for a rate one per particle volume.
double spill_particle_estimate(const scene::SourceSpec& s, double spacing, double kappa) {
  const double slots = kPi * s.radius * s.radius / (spacing * spacing);
  if (!(s.spill_rate > 0.0)) return slots;
  const double q = s.spill_rate / (2.0 * kPi * s.radius);
  const double particle = std::cbrt(q * q / kGravity) * spacing * spacing / kernels::lattice_sum<2>(kappa);
  return slots + s.spill_rate * s.spill_duration / particle;
}

// A spill's particles on the run's lattice: the disc must lie on the DEM and hold lattice points
// on valid terrain.
boundaries::Spill make_spill(const scene::SourceSpec& s, const terrain::Dem& dem, double spacing, double kappa) {
  const auto& geo = dem.geo;
  const auto e = geo.extent();
  const std::string who = s.name == s.origin ? s.name : "source '" + s.name + "' (" + s.origin + ")";
  if (s.centre.x() - s.radius < e[0] || s.centre.x() + s.radius > e[2] || s.centre.y() - s.radius < e[1] ||
      s.centre.y() + s.radius > e[3])
    throw InputError(who + ": the spill's disc (centre (" + format_number(s.centre.x(), 12) + ", " +
                     format_number(s.centre.y(), 12) + "), radius " + format_number(s.radius) +
                     " m) reaches past the DEM extent x " + format_number(e[0], 12) + " .. " + format_number(e[2], 12) +
                     ", y " + format_number(e[1], 12) + " .. " + format_number(e[3], 12) +
                     "; move it or shrink the radius so that the liquid starts on the DEM");
  std::vector<Vec2> slots = boundaries::disc_slots(geo.to_local(Vec2(e[0], e[1])), spacing, geo.to_local(s.centre),
                                                   s.radius, [&](const Vec2& p) { return inside_valid_cell(dem, p); });
  if (slots.empty())
    throw InputError(who + ": the spill's disc of radius " + format_number(s.radius) + " m holds no point of the " +
                     format_number(spacing) + " m particle lattice on valid terrain; use a radius of at least " +
                     format_number(spacing) + " m or a finer --spacing");
  boundaries::Spill spill(scene::spill_release(s, geo), std::move(slots), spacing, kappa);
  log::info(who + ": spills " +
            (s.spill_rate > 0.0 ? format_number(s.spill_rate, 6) + " m3/s for " + format_number(s.spill_duration, 6) +
                                      " s (particles of " + format_number(spill.particle_volume(), 4) + " m3, depth " +
                                      format_number(spill.reference_depth(), 4) + " m)"
                                : format_number(s.spill_volume, 6) + " m3 (" +
                                      format_number(spill.reference_depth(), 4) + " m deep on the disc)") +
            " carrying " + format_number(s.c0, 6) + " kg/m3, on " + std::to_string(spill.slot_count()) +
            " lattice points of the disc");
  return spill;
}

// ---------------------------------------------------------------------------------------------


// The time step follows min(h, h_b): on a DEM much finer than the particle spacing the bed's
// smoothing length sets it, not the particles'. Says so, and how to average the bed.
void note_fine_bed(const scene::Scene& sc, const terrain::GeoReference& geo, double spacing) {
  const double h_b = sc.number("bed.kappa") * 0.5 * (geo.pixel_width() + geo.pixel_height());
  const double h0 = sc.number("fluid.kappa") * spacing;
  if (!(h_b < 0.75 * h0)) return;
  log::info("the DEM's cells (" + format_number(geo.pixel_width(), 6) + " m) are finer than the particle spacing (" +
            format_number(spacing, 6) + " m): the time step follows the bed's smoothing length h_b = " +
            format_number(h_b, 6) + " m rather than the particles' h = " + format_number(h0, 6) +
            " m; --set bed.spacing_m=" + format_number(spacing, 6) +
            " averages the bed (and the output grid) onto the particle spacing, with about h / h_b times fewer steps");
}

}  // namespace

Inputs load_inputs(const scene::Scene& sc, const fs::path& scene_file, const ForecastRequest& rq) {
  const auto& flag_sources = rq.flag_sources;
  Inputs in;
  if (sc.string("dem.file").empty()) throw InputError("no DEM given: use --dem FILE or dem.file in the scene");
  io::DemReadOptions read;
  read.geographic = io::geographic_policy_from_name(sc.string("dem.geographic"));
  read.bed_spacing_m = sc.number("bed.spacing_m");
  in.dem = io::read_dem(sc.string("dem.file"), read);
  const auto& geo = in.dem.geo;
  in.roughness = sc.is_number("roughness") ? io::constant_roughness(sc.number("roughness"))
                                           : io::read_roughness(sc.string("roughness"), in.dem);

  // Sources: the scene's [[source]] tables, then the --source flags.
  if (rq.sources) {
    in.source_specs = *rq.sources;
  } else {
    if (!scene_file.empty()) in.source_specs = scene::load_sources(scene_file);
    in.source_specs.insert(in.source_specs.end(), flag_sources.begin(), flag_sources.end());
  }
  // Species: the [[pollutant]] tables (none: one conservative pollutant, config.species empty).
  if (!scene_file.empty()) in.pollutant_specs = scene::load_pollutants(scene_file);
  // A spill's pollutant comes with its liquid, so it is no pollutant source of its own.
  bool spill = false;
  {
    std::vector<transport::Source> all = io::resolve_sources(in.source_specs, geo);
    for (std::size_t k = 0; k < all.size(); ++k) {
      const auto& spec = in.source_specs[k];
      const std::size_t species = scene::species_index(in.pollutant_specs, spec.pollutant, spec.origin);
      if (spec.spills() && species != 0)
        throw InputError(spec.origin + ": a spill's liquid carries the first [[pollutant]] ('" +
                         in.pollutant_specs.front().name + "'); put '" + spec.pollutant +
                         "' first or release it with a [[source]] of its own");
      all[k].species = species;
      if (spec.spills()) spill = true;
      else in.sources.push_back(std::move(all[k]));
    }
  }
  double c0_max = 0.0;
  for (std::size_t k = 0; k < in.source_specs.size(); ++k) {
    const auto& s = in.source_specs[k];
    if (s.shape == scene::SourceShape::kDisc && !inside_valid_cell(in.dem, geo.to_local(s.centre)))
      throw InputError((s.name == s.origin ? s.name : "source '" + s.name + "' (" + s.origin + ")") +
                       ": its centre (" + format_number(s.centre.x(), 12) +
                       ", " + format_number(s.centre.y(), 12) +
                       ") lies outside the DEM's valid cells (outside the raster or on nodata)");
    if (!s.continuous) c0_max = std::max(c0_max, s.c0);
  }

  // Initial water: a level fill from a seed (default: the first source's centre) or a raster.
  const double level = sc.number("water.level");
  setup::WaterGrid water;
  if (std::isfinite(level)) {
    Vec2 seed_map;
    if (!sc.string("water.seed").empty()) {
      const auto v = numbers_in(sc.string("water.seed"), 2, "water.seed (--water-seed)", "\"X,Y\"");
      seed_map = Vec2(v[0], v[1]);
    } else if (!in.source_specs.empty() && in.source_specs[0].shape == scene::SourceShape::kDisc) {
      seed_map = in.source_specs[0].centre;
    } else {
      throw InputError("water.level is set but there is no seed: give --water-seed X,Y (or a disc source)");
    }
    water = setup::fill_from_seed(in.dem, level, geo.to_local(seed_map), dam_of(sc, geo));
    in.water_method = "level";
  } else if (!sc.string("water.depth_file").empty()) {
    water = io::read_initial_depth(sc.string("water.depth_file"), geo);
    setup::clear_nodata_cells(water, in.dem);
    in.water_method = "depth_file";
  }
  in.spacing = sc.number("fluid.spacing_m") > 0.0 ? sc.number("fluid.spacing_m") : geo.pixel_width();
  note_fine_bed(sc, geo, in.spacing);

  // Open boundaries: the scene's [[open_boundary]] tables, then --inflow and --outflow.
  if (!scene_file.empty()) in.boundary_specs = scene::load_open_boundaries(scene_file);
  in.boundary_specs.insert(in.boundary_specs.end(), rq.flag_boundaries.begin(), rq.flag_boundaries.end());
  bool inflow = false;
  for (const auto& spec : in.boundary_specs) {
    in.config.open_boundaries.push_back(scene::resolve_open_boundary(
        spec, geo, [&](const Vec2& p) { return inside_valid_cell(in.dem, p); }, in.spacing));
    inflow = inflow || spec.kind == boundaries::OpenBoundaryKind::kInflow;
  }
  if (water.source.empty() && !inflow && !spill && !in.source_specs.empty() &&
      in.source_specs[0].shape == scene::SourceShape::kDisc) {
    in.depression = fill_source_depression(sc, in.dem, in.source_specs[0]);
    in.depression_seed = in.source_specs[0].centre;
    water = std::move(in.depression->water);
    in.water_method = "depression";
  }
  if (water.source.empty()) {
    if (!inflow && !spill)
      throw InputError(
          "no initial water: give --water-level Z (with --water-seed X,Y), --initial-depth FILE, an inflow "
          "(--inflow or an [[open_boundary]] with kind = \"inflow\") to start dry, or a --source with "
          "--spill-volume V or --spill-rate Q,T that brings its own liquid");
    water = setup::WaterGrid{};
    water.source = spill ? (inflow ? "dry start (water comes from the spills and the inflows)"
                                   : "dry start (the water is the spills' own liquid)")
                         : "dry start (water enters through the inflows)";
    in.water_method = "dry";
  }
  in.water_source = water.source;
  double spill_particles = 0.0;
  for (const auto& s : in.source_specs)
    if (s.spills()) spill_particles += spill_particle_estimate(s, in.spacing, sc.number("fluid.kappa"));
  if (!water.depth.empty() || spill) {
    // Refuse a run that would exhaust the machine before its particles are allocated.
    auto need = estimate_run_memory(sc, in.dem, water, in.spacing, spill_particles);
    if (!need.fits)
      throw InputError("the run would not fit: " + setup::describe(need) + "; use --spacing " +
                       format_number(need.fitting_spacing_m, 6) + " m or larger (fluid.spacing_m)");
  }
  if (!water.depth.empty())
    in.water = setup::seed_particles(water, in.dem, in.spacing, sc.number("fluid.kappa"),
                                     sc.number("water.min_depth_m"), setup::DepthSampling::kAuto, &in.seed);
  in.bed.emplace(in.dem, in.roughness, sc.number("bed.kappa"));
  in.sampler.emplace(*in.bed, terrain::bed_operator_from_name(sc.string("bed.operator")));
  if (water.level) {
    // A level fill is a lake at rest: its surface must be flat for the bed the solver sees (the
    // smoothed bed sampler, not the raw or bilinear DEM), or it starts to slosh at t = 0. Each
    // particle's depth is therefore level - b(x) with the solver's b; particles left with less
    // than the minimum depth are dropped (the time loop then calibrates the masses).
    const double s_lattice = kernels::lattice_sum<2>(sc.number("fluid.kappa"));
    const double min_depth = std::max(sc.number("water.min_depth_m"), 1e-9);
    auto& f = in.water;
    std::vector<std::uint8_t> keep(f.size(), 1);
    double volume = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) {
      const auto b = in.sampler->sample(Vec2(f.x[i], f.y[i]));
      const double d = b.inside() ? *water.level - b.elevation : 0.0;
      if (!(d >= min_depth)) {
        keep[i] = 0;
        continue;
      }
      f.rho[i] = f.rho0[i] = kWaterDensity * d;
      f.mass[i] = kWaterDensity * d * in.spacing * in.spacing / s_lattice;
      volume += f.mass[i] / kWaterDensity;
    }
    f.compact(keep);
    if (f.size() == 0) throw InputError("the level fill leaves no water above the smoothed bed: raise water.level");
    log::info("depths taken from the solver's bed for a flat initial surface: " + std::to_string(f.size()) +
              " particles, volume " + format_number(volume, 6) + " m^3 (filled grid " +
              format_number(water.volume(), 6) + " m^3)");
    in.seed.count = f.size();
    in.seed.particle_volume_m3 = volume;
  }

  // Times and thresholds.
  in.duration = sc.number("run.duration_s");
  in.every = output_interval(sc);
  const std::string start = sc.string("run.start_time");
  in.start_s = start.empty() ? utc::now_seconds() : utc::parse_iso8601(start, "run.start_time");
  in.arrival_threshold = sc.number("output.arrival_threshold") > 0.0 ? sc.number("output.arrival_threshold")
                                                                     : 0.01 * (c0_max > 0.0 ? c0_max : 1.0);
  in.depth_threshold = sc.number("output.depth_threshold_m");
  in.dry_depth = sc.number("output.dry_depth_m");
  in.envelope_travel = sc.number("output.envelope_travel");
  in.write = {sc.boolean("output.snapshots"), sc.boolean("output.quicklooks"), sc.boolean("output.particles"),
              sc.boolean("output.netcdf"), sc.boolean("output.qgis_project")};
  in.threads = static_cast<int>(sc.integer("run.threads"));
  in.interrupt_after = sc.number("run.interrupt_after_s");
  in.gauges = parse_gauges(sc.string("output.gauges"), sc.string("output.gauges_file"), in.dem);
  if (!scene_file.empty()) in.receptor_specs = scene::load_receptors(scene_file);
  in.receptor_specs.insert(in.receptor_specs.end(), rq.flag_receptors.begin(), rq.flag_receptors.end());
  {
    std::vector<std::string> species;
    for (const auto& p : in.pollutant_specs) species.push_back(p.name);
    scene::resolve_receptor_thresholds(in.receptor_specs, in.arrival_threshold, species);
  }
  in.hazard = hazard_curves(sc);
  in.grid = io::make_grid(geo, sc.number("output.resolution_m")).geo;

  // Solver: the bed, the DEM's edge and nodata cells as walls, the models of the scene.
  // Open boundaries: no wall in their gates (the line, its buffer strip and up to one DEM cell in
  // front of it), and no initial water behind them.
  const auto open_boundaries = std::move(in.config.open_boundaries);
  int layers = 0;
  for (const auto& b : open_boundaries) layers = std::max(layers, b.layers);
  const double behind = (layers + 4.0 * sc.number("fluid.kappa")) * in.spacing;  // the strip and 2 h beyond
  const double ahead = std::max(geo.pixel_width(), geo.pixel_height());
  in.walls.emplace(boundaries::open_gates(boundaries::dem_wall_polylines(in.dem), open_boundaries, ahead, behind),
                   0.5 * in.spacing);
  if (!open_boundaries.empty() && in.water.size() > 0) {
    auto& f = in.water;
    std::vector<std::uint8_t> keep(f.size(), 1);
    std::size_t dropped = 0;
    for (std::size_t i = 0; i < f.size(); ++i)
      for (const auto& b : open_boundaries) {
        const Vec2 l = b.local(Vec2(f.x[i], f.y[i]));
        if (l.x() < 0.0 && l.x() > -behind && l.y() >= 0.0 && l.y() <= b.length()) keep[i] = 0;
      }
    for (auto k : keep) dropped += k ? 0 : 1;
    if (dropped > 0) {
      f.compact(keep);
      log::info(std::to_string(dropped) + " initial particles behind open boundaries removed");
    }
  }
  in.config = scene::simulation_config(sc, 2);
  in.config.open_boundaries = open_boundaries;
  in.config.open_boundary_spacing = in.spacing;
  in.config.virtual_walls = &*in.walls;
  if (!scene_file.empty()) in.zone_specs = scene::load_refine_zones(scene_file);
  in.config.refinement = scene::refinement_settings(
      sc, geo, in.zone_specs, [&geo](const fs::path& file) { return io::read_source_mask(file, geo); });
  in.config.sources = in.sources;
  in.config.species = scene::resolve_pollutants(in.pollutant_specs, sc.number("transport.water_temperature_c"));
  for (const auto& s : in.source_specs)
    if (s.spills()) in.config.spills.push_back(make_spill(s, in.dem, in.spacing, sc.number("fluid.kappa")));
  return in;
}

}  // namespace sphflood::run::detail
