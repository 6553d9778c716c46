// The forecasting run: inputs checked, initial water and sources, the time loop with envelopes,
// gauges and outputs at output times, progress, checkpoint on interrupt, resume.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "sphflood/scene/open_boundaries.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/scene/sources.hpp"

namespace sphflood::run {

struct ForecastRequest {
  scene::Scene scene;                           // resolved: defaults < file < flags < --set
  std::filesystem::path scene_file;             // for its [[source]] tables; empty: none
  std::vector<scene::SourceSpec> flag_sources;  // --source flags
  std::vector<scene::OpenBoundarySpec> flag_boundaries;  // --inflow / --outflow flags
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

// Asks the running forecast to stop after the current step (async-signal-safe).
void request_interrupt();

}  // namespace sphflood::run
