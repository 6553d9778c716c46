// The inputs of a forecast: the scene's DEM, roughness, initial water, sources, open
// boundaries, refinement zones and gauges, read and checked before any output is written.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/io/hazard.hpp"
#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/run/forecast.hpp"
#include "sphflood/run/gauges.hpp"
#include "sphflood/scene/open_boundaries.hpp"
#include "sphflood/scene/pollutants.hpp"
#include "sphflood/scene/receptors.hpp"
#include "sphflood/scene/refine_zones.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/scene/sources.hpp"
#include "sphflood/setup/depression.hpp"
#include "sphflood/setup/seeding.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"
#include "sphflood/transport/sources.hpp"

namespace sphflood::run::detail {

// Which files the run writes (the output.* switches).
struct OutputSwitches {
  bool snapshots = true;     // rasters per output time
  bool quicklooks = true;    // PNG maps
  bool particles = true;     // particle snapshots (HDF5 + XDMF)
  bool netcdf = true;        // forecast.nc
  bool qgis_project = true;  // forecast.qgz
};

// Everything the run needs, read and checked before any output is written.
struct Inputs {
  terrain::Dem dem;
  terrain::Roughness roughness;
  std::optional<terrain::BedParticles> bed;
  std::optional<terrain::BedSampler> sampler;
  std::optional<boundaries::VirtualWalls> walls;
  particles::FluidParticles water;
  setup::SeedReport seed;
  std::string water_source;
  std::string water_method;  // level | depth_file | depression | dry
  std::optional<setup::DepressionWater> depression;  // set when the default fill chose the water (grid moved out)
  Vec2 depression_seed{0.0, 0.0};                     // map point the default fill started from
  std::vector<scene::SourceSpec> source_specs;
  std::vector<scene::PollutantSpec> pollutant_specs;  // [[pollutant]] tables; none: one conservative pollutant
  std::vector<transport::Source> sources;
  std::vector<scene::OpenBoundarySpec> boundary_specs;
  std::vector<scene::RefineZoneSpec> zone_specs;
  std::vector<Gauge> gauges;
  std::vector<scene::ReceptorSpec> receptor_specs;  // thresholds resolved
  io::HazardCurves hazard;                          // the hazard.* keys
  integrate::SimulationConfig config;
  double spacing = 0.0, duration = 0.0, every = 0.0;
  std::int64_t start_s = 0;  // calendar time of t = 0, seconds since 1970 (UTC): run.start_time
  double arrival_threshold = 0.0, depth_threshold = 0.0, dry_depth = 0.0;
  double envelope_travel = 0.0;  // output.envelope_travel: the envelopes' sampling cadence
  OutputSwitches write;
  int threads = 0;               // run.threads (0: OpenMP's default)
  double interrupt_after = 0.0;  // run.interrupt_after_s (tests: stop as a signal would)
  terrain::GeoReference grid;
};

// Reads every input the scene names (flags already applied) and builds the particles.
Inputs load_inputs(const scene::Scene& sc, const std::filesystem::path& scene_file, const ForecastRequest& rq);

// Whether the local point lies in a valid (not nodata) DEM cell.
bool inside_valid_cell(const terrain::Dem& dem, Vec2 local);

}  // namespace sphflood::run::detail
