// The forecasting run: inputs checked, initial water and sources, the time loop with envelopes,
// gauges and outputs at output times, progress, checkpoint on interrupt, resume.
#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "sphflood/scene/open_boundaries.hpp"
#include "sphflood/scene/receptors.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/scene/sources.hpp"

namespace sphflood::integrate {
class Simulation;
}

namespace sphflood::run {

struct ForecastRequest {
  scene::Scene scene;                           // resolved: defaults < file < flags < --set
  std::filesystem::path scene_file;             // for its [[source]] tables; empty: none
  std::vector<scene::SourceSpec> flag_sources;  // --source flags
  // Set: these sources instead of the scene file's [[source]] tables and the flags (an ensemble
  // member's moved source).
  std::optional<std::vector<scene::SourceSpec>> sources;
  std::vector<scene::OpenBoundarySpec> flag_boundaries;  // --inflow / --outflow flags
  std::vector<scene::ReceptorSpec> flag_receptors;       // --receptor flags
  bool overwrite = false;   // replace a run already in the output folder
  bool progress = true;     // progress on stderr
  std::filesystem::path resume;  // non-empty: continue the interrupted run in this folder
};

// Exit codes beyond core::ExitCode: a run stopped by SIGINT/SIGTERM after writing a checkpoint.
inline constexpr int kExitInterrupted = 130;

// Runs the forecast; returns the process exit code (0, or kExitInterrupted). Bad inputs throw
// InputError before anything is written; a numerical failure writes summary.json with status
// "failed" and throws NumericalError.
int run_forecast(const ForecastRequest& request);

// The interval between output times: run.output_every_s, or a tenth of run.duration_s when
// that is 0.
double output_interval(const scene::Scene& scene);

// The Simulation of a scene, built exactly as run_forecast builds it (inputs read and checked,
// initial water, sources, walls) together with the inputs it points to, and nothing written
// (`sphflood bench --scene`). Bad inputs throw InputError.
class SceneSimulation {
 public:
  SceneSimulation(const scene::Scene& scene, const std::filesystem::path& scene_file);
  ~SceneSimulation();
  SceneSimulation(const SceneSimulation&) = delete;
  SceneSimulation& operator=(const SceneSimulation&) = delete;
  integrate::Simulation& simulation();

 private:
  struct Parts;
  std::unique_ptr<Parts> parts_;
};

// Asks the running forecast to stop after the current step (async-signal-safe).
void request_interrupt();

}  // namespace sphflood::run
