// `sphflood ensemble`: flags to an EnsembleRequest, signal handling, then the ensemble.
#include <csignal>

#include "sphflood/cli/commands.hpp"
#include "sphflood/ensemble/ensemble_run.hpp"
#include "sphflood/run/forecast.hpp"

namespace sphflood::cli {

namespace {
// Ctrl-C stops the running member at its next step (it is rerun whole on --resume).
extern "C" void on_ensemble_signal(int) { run::request_interrupt(); }
}  // namespace

int run_ensemble(const EnsembleOptions& o) {
  ensemble::EnsembleRequest rq;
  rq.scene_file = o.scene;
  rq.assignments = o.assignments;
  if (o.members >= 0) rq.members = o.members;
  if (o.seed >= 0) rq.seed = o.seed;
  rq.out = o.out;
  rq.threads = o.threads;
  rq.resume = o.resume;
  rq.overwrite = o.overwrite;
  rq.quiet = o.quiet;
  std::signal(SIGINT, on_ensemble_signal);
  std::signal(SIGTERM, on_ensemble_signal);
  const int code = ensemble::run_ensemble(rq);
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  return code;
}

}  // namespace sphflood::cli
