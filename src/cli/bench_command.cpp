// `sphflood bench`: the time loop on a synthetic dam break or a scene, timed by phase, with memory.
#include <omp.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "sphflood/bench/bench.hpp"
#include "sphflood/cli/commands.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/run/forecast.hpp"
#include "sphflood/scene/scene.hpp"

namespace sphflood::cli {

namespace {

// The scene's whole forecast as `sphflood run` executes it (every observer and output, into a
// temporary folder removed afterwards), from its summary.json: wall time, particle-steps/s and
// the shares of its phases.
nlohmann::json time_whole_run(const BenchOptions& o) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("sphflood_bench_run_" + std::to_string(getpid()));
  run::ForecastRequest rq;
  rq.scene.load_file(o.scene);
  for (const auto& a : o.assignments) rq.scene.apply_assignment(a);
  rq.scene.set("output.dir", dir.string(), "sphflood bench --whole-run");
  rq.scene_file = o.scene;
  rq.overwrite = true;
  rq.progress = false;
  std::error_code ec;
  nlohmann::json summary;
  try {
    run::run_forecast(rq);
    std::ifstream in(dir / "summary.json");
    summary = nlohmann::json::parse(in);
  } catch (...) {
    fs::remove_all(dir, ec);
    throw;
  }
  fs::remove_all(dir, ec);
  const double wall = summary.at("wall_time_s").get<double>();
  const auto& phases = summary.at("wall_time_by_phase_s");
  nlohmann::json j = {{"wall_s", wall},
                      {"steps", summary.at("steps")},
                      {"simulated_s", summary.at("simulated_time_s")},
                      {"particle_steps_per_s", summary.at("particle_steps_per_s")}};
  for (const char* phase : {"setup", "solver", "observers", "outputs", "checkpoint", "other"})
    j[std::string("share_") + phase] = wall > 0.0 ? phases.at(phase).get<double>() / wall : 0.0;
  return j;
}

}  // namespace

int run_bench(const BenchOptions& o) {
  if (o.steps < 1) throw InputError("--steps " + std::to_string(o.steps) + ": at least one timed step");
  if (o.warmup < 0) throw InputError("--warmup " + std::to_string(o.warmup) + ": must not be negative");
  if (o.threads < 1) throw InputError("--threads " + std::to_string(o.threads) + ": at least one thread");
  if (o.particles < 4) throw InputError("--particles " + std::to_string(o.particles) + ": at least 4");
  const bench::Transport transport = bench::transport_from_name(o.transport);
  if (o.concentration != "step" && o.concentration != "ramp")
    throw InputError("--concentration must be step or ramp (got \"" + o.concentration + "\")");
  if (o.scene.empty() && !o.assignments.empty()) throw InputError("--set needs --scene (it overrides scene keys)");
  if (o.scene.empty() && o.whole_run) throw InputError("--whole-run needs --scene (it runs the scene's forecast)");
  omp_set_num_threads(o.threads);

  // Everything the run allocates from here on is charged to the particles: their arrays, the
  // ghosts, the neighbour lists, the solver's and the diffusion's work arrays (and, for a
  // scene, its terrain inputs).
  const std::size_t rss_before = bench::resident_bytes();
  std::unique_ptr<run::SceneSimulation> scene_sim;
  std::unique_ptr<integrate::Simulation> dam_sim;
  integrate::Simulation* sim = nullptr;
  double duration = 0.0, every = 0.0;  // the scene's run, for --whole-run
  if (!o.scene.empty()) {
    scene::Scene sc;
    sc.load_file(o.scene);
    for (const auto& a : o.assignments) sc.apply_assignment(a);
    duration = sc.number("run.duration_s");
    every = run::output_interval(sc);
    scene_sim = std::make_unique<run::SceneSimulation>(sc, o.scene);
    sim = &scene_sim->simulation();
  } else {
    bench::DamBreakOptions d;
    d.particles = static_cast<std::size_t>(o.particles);
    d.transport = transport;
    d.diffusivity = o.diffusivity;
    d.ramp = o.concentration == "ramp";
    bench::DamBreak scene = bench::make_dam_break(d);
    dam_sim = std::make_unique<integrate::Simulation>(std::move(scene.particles), scene.config);
    sim = dam_sim.get();
  }
  // With --whole-run the solver alone walks the whole run's trajectory (same steps, same flow),
  // so that the ratio of the two rates is what the observers and outputs cost; the first steps
  // of a dam break are cheaper per particle than its later ones.
  const bench::StepTiming t =
      o.whole_run ? bench::time_run_steps(*sim, duration, every) : bench::time_steps(*sim, o.warmup, o.steps);
  const std::size_t peak = bench::peak_resident_bytes();
  const double bytes_per_particle =
      peak > rss_before ? static_cast<double>(peak - rss_before) / static_cast<double>(t.particles) : 0.0;

  nlohmann::json whole;
  if (o.whole_run) {
    whole = time_whole_run(o);
    whole["ratio_to_solver_only"] =
        t.particle_steps_per_s > 0.0 ? whole["particle_steps_per_s"].get<double>() / t.particle_steps_per_s : 0.0;
  }

  const std::string what = o.scene.empty() ? "dam_break" : o.scene;
  if (o.json) {
    nlohmann::json j = {
        {"scene", what},
        {"transport", o.scene.empty() ? bench::to_string(transport) : "scene"},
        {"concentration", o.scene.empty() ? o.concentration : "scene"},
        {"particles", t.particles},
        {"steps", t.steps},
        {"warmup_steps", o.whole_run ? 0L : o.warmup},
        {"threads", o.threads},
        {"wall_s", t.wall_s},
        {"particle_steps_per_s", t.particle_steps_per_s},
        {"cpu_s", t.cpu_s},
        {"particle_steps_per_cpu_s", t.particle_steps_per_cpu_s},
        {"load_average", t.load_average},
        {"share_neighbours", t.shares.neighbours},
        {"share_density", t.shares.density},
        {"share_forces", t.shares.forces},
        {"share_transport", t.shares.transport},
        {"share_bookkeeping", t.shares.bookkeeping},
        {"limiter_quiet_share", t.quiet_share},
        {"peak_rss_bytes", peak},
        {"bytes_per_particle", bytes_per_particle},
        {"memory_method", "(peak RSS - RSS before the particles were built) / particles"},
    };
    if (o.whole_run) j["whole_run"] = whole;
    std::cout << j.dump() << '\n';
    return 0;
  }
  std::printf("scene                  %s\n", what.c_str());
  if (o.scene.empty()) {
    std::printf("transport              %s\n", bench::to_string(transport).c_str());
    std::printf("pollutant              %s\n", o.concentration.c_str());
  }
  std::printf("particles              %zu\n", t.particles);
  if (o.whole_run)
    std::printf("steps                  %ld (the solver alone over the whole run's %g s)\n", t.steps, duration);
  else
    std::printf("steps                  %ld (after %ld warm-up steps)\n", t.steps, o.warmup);
  std::printf("threads                %d\n", o.threads);
  std::printf("wall seconds           %.3f\n", t.wall_s);
  std::printf("particle-steps/s       %.4g\n", t.particle_steps_per_s);
  std::printf("cpu seconds            %.3f (%.4g particle-steps per CPU second; load average %.2f)\n", t.cpu_s,
              t.particle_steps_per_cpu_s, t.load_average);
  std::printf("share neighbours       %.3f\n", t.shares.neighbours);
  std::printf("share density/h        %.3f\n", t.shares.density);
  std::printf("share forces           %.3f\n", t.shares.forces);
  std::printf("share transport        %.3f\n", t.shares.transport);
  std::printf("share bookkeeping      %.3f\n", t.shares.bookkeeping);
  if (t.quiet_share > 0.0)
    std::printf("limiter skipped        %.3f of the particle sub-steps (C uniform around them)\n", t.quiet_share);
  std::printf("peak resident memory   %.1f MiB\n", static_cast<double>(peak) / (1024.0 * 1024.0));
  std::printf("bytes per particle     %.0f  (peak RSS - RSS before the particles, / particles)\n",
              bytes_per_particle);
  if (o.whole_run) {
    std::printf("whole run              %.3f s, %ld steps to t = %.6g s (as `sphflood run`, outputs included)\n",
                whole["wall_s"].get<double>(), whole["steps"].get<long>(), whole["simulated_s"].get<double>());
    std::printf("whole particle-steps/s %.4g (%.3f of the solver alone above)\n",
                whole["particle_steps_per_s"].get<double>(), whole["ratio_to_solver_only"].get<double>());
    std::printf("whole-run shares       setup %.3f, solver %.3f, observers %.3f, outputs %.3f, other %.3f\n",
                whole["share_setup"].get<double>(), whole["share_solver"].get<double>(),
                whole["share_observers"].get<double>(), whole["share_outputs"].get<double>(),
                whole["share_other"].get<double>() + whole["share_checkpoint"].get<double>());
  }
  return 0;
}

}  // namespace sphflood::cli
