// The forecast run of `sphflood run`: its state and steps (forecast.cpp) and what it writes
// at output times and at its end (forecast_outputs.cpp).
#pragma once

#include <chrono>
#include <cmath>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "forecast_inputs.hpp"
#include "snapshot_fields.hpp"

#include "sphflood/core/text.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/io/envelope_cadence.hpp"
#include "sphflood/io/envelopes.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/io/hazard.hpp"
#include "sphflood/io/netcdf_stack.hpp"
#include "sphflood/io/raster_writer.hpp"
#include "sphflood/io/species_envelopes.hpp"
#include "sphflood/io/time_tag.hpp"
#include "sphflood/run/forecast.hpp"
#include "sphflood/run/gauges.hpp"
#include "sphflood/run/progress.hpp"
#include "sphflood/run/receptors.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::run::detail {
namespace fs = std::filesystem;
using text::format_number;

class Forecast {
 public:
  // Wall seconds per phase of the run (the solver's own phases are integrate::PhaseTimes).
  struct Phases {
    double setup = 0.0, solver = 0.0, observers = 0.0, outputs = 0.0, checkpoint = 0.0;
  };
  Forecast(const ForecastRequest& rq, scene::Scene sc, fs::path out, fs::path scene_file)
      : rq_(rq),
        sc_(std::move(sc)),
        out_(std::move(out)),
        in_(load_inputs(sc_, scene_file, rq)),
        time_tag_(in_.every, in_.duration),
        cadence_(in_.envelope_travel),
        snapshot_fields_(snapshot_fields(in_.config.species, pollutant_label())) {
    // Placed here, with the inputs, so that a receptor off the DEM stops the run before anything is written.
    std::vector<std::string> species;
    for (const auto& sp : in_.config.species) species.push_back(sp.name);
    receptors_.emplace(in_.receptor_specs, in_.dem, in_.grid, *in_.sampler, in_.dry_depth, species);
    // A release or a spill's start is seen by the envelopes at the step that reaches it.
    for (const auto& source : in_.source_specs) cadence_.add_event(source.start);
  }

  int run(bool resume);

 private:
  // The run's stages (forecast.cpp).
  void make_observers();
  void start_fresh();
  bool step_to(double t_out, bool resume, Progress& progress);
  int stop_interrupted(double t_out, Progress& progress);
  void complete();
  io::ParticleFields fields() const;
  void observe(double t, double dt, bool force);
  void keep_last_good();
  std::string write_last_good() const;
  void open_netcdf(bool resume);
  void finish_netcdf();
  void write_outputs(double t);
  void write_particles(const std::string& tag, double t) const;
  void write_envelopes();
  void restyle_snapshots();
  void write_results_so_far(const std::string& note);
  void write_species_envelopes();
  // The first species' name in band descriptions: "pollutant" unless a [[pollutant]] names it.
  std::string pollutant_label() const {
    return in_.config.species.empty() ? std::string("pollutant") : in_.config.species.front().name;
  }
  void write_project(const std::string& note);
  void quicklook(const fs::path& png, const io::RasterGrid& field, const std::string& title,
                 const std::string& name, double c_top) const;
  void write_summary(const std::string& status, const std::string& reason);
  integrate::PhaseTimes solver_phases() const;
  double wall_seconds() const;
  void checkpoint();
  void restore();
  nlohmann::json record() const;

  const ForecastRequest& rq_;
  scene::Scene sc_;
  fs::path out_;
  // Set before the inputs are read: the run's wall time and its set-up phase start here.
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  Inputs in_;
  io::TimeTag time_tag_;  // the t000400 / t000001.500 part of the per-output file names
  io::EnvelopeCadence cadence_;  // when observe() samples the output grid
  std::vector<SnapshotField> snapshot_fields_;  // what write_outputs writes at each output time
  std::optional<integrate::Simulation> sim_;
  // The particles after the last step that passed the stability watch, written as
  // last_good_particles.h5 when a later step fails (copied every step: nine arrays, reusing
  // their capacity).
  struct LastGood {
    double t = -1.0;
    std::vector<double> x, y, bed, depth, conc, u, v, mass, h;
  } last_good_;
  std::optional<io::GridSampler> grid_;
  std::optional<io::Envelopes> envelopes_;
  std::optional<io::SpeciesEnvelopes> species_envelopes_;  // species 1, 2, ... (none for one pollutant)
  std::vector<double> species_c_max_;                      // their largest C so far (legends)
  std::optional<GaugeRecorder> gauges_;
  std::optional<io::HazardEnvelopes> hazard_;
  std::optional<ReceptorMonitor> receptors_;
  std::optional<io::NetcdfStack> netcdf_;  // forecast.nc, a record per output time (output.netcdf)
  std::vector<double> outputs_written_;
  // Per snapshot series (concentration, depth, speed): its colour ramp and the largest top of
  // its snapshots' ranges, so that every frame of the series is styled on one range at the end.
  struct SeriesStyle {
    io::ColourRamp ramp = io::ColourRamp::kDepth;
    double top = 0.0;
  };
  std::map<std::string, SeriesStyle> series_style_;
  std::vector<double> refine_per_output_;  // splits, merges per output interval (pairs)
  long next_output_ = 0;  // index k of the next output time k * every
  double wall_before_ = 0.0;  // s spent in earlier sessions of a resumed run
  double dt_min_ = std::numeric_limits<double>::infinity(), dt_max_ = 0.0;
  double c_min_ = std::numeric_limits<double>::infinity(), c_max_ = 0.0;
  std::size_t initial_particles_ = 0;
  double initial_water_ = 0.0;
  // Wall seconds per phase, earlier sessions of a resumed run included; the solver's own phases
  // of earlier sessions are in solver_before_ (this session's are the Simulation's timers).
  Phases phases_;
  integrate::PhaseTimes solver_before_;
  double particle_steps_ = 0.0;  // sum over the steps of the fluid particles stepped
  double session_particle_steps_ = 0.0;  // the same, this session only (the progress line's rate)
};

// The colour ramp of a snapshot series: concentration's for C, the depth ramp for depth and speed.
io::ColourRamp series_ramp(const std::string& name);

}  // namespace sphflood::run::detail
