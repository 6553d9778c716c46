// `sphflood bench`: the time loop on a synthetic dam break or a scene, timed by phase, with memory.
#include <omp.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "sphflood/bench/bench.hpp"
#include "sphflood/cli/commands.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/run/forecast.hpp"
#include "sphflood/scene/scene.hpp"

namespace sphflood::cli {

int run_bench(const BenchOptions& o) {
  if (o.steps < 1) throw InputError("--steps " + std::to_string(o.steps) + ": at least one timed step");
  if (o.warmup < 0) throw InputError("--warmup " + std::to_string(o.warmup) + ": must not be negative");
  if (o.threads < 1) throw InputError("--threads " + std::to_string(o.threads) + ": at least one thread");
  if (o.particles < 4) throw InputError("--particles " + std::to_string(o.particles) + ": at least 4");
  const bench::Transport transport = bench::transport_from_name(o.transport);
  if (o.concentration != "step" && o.concentration != "ramp")
    throw InputError("--concentration must be step or ramp (got \"" + o.concentration + "\")");
  if (o.scene.empty() && !o.assignments.empty()) throw InputError("--set needs --scene (it overrides scene keys)");
  omp_set_num_threads(o.threads);

  // Everything the run allocates from here on is charged to the particles: their arrays, the
  // ghosts, the neighbour lists, the solver's and the diffusion's work arrays (and, for a
  // scene, its terrain inputs).
  const std::size_t rss_before = bench::resident_bytes();
  std::unique_ptr<run::SceneSimulation> scene_sim;
  std::unique_ptr<integrate::Simulation> dam_sim;
  integrate::Simulation* sim = nullptr;
  if (!o.scene.empty()) {
    scene::Scene sc;
    sc.load_file(o.scene);
    for (const auto& a : o.assignments) sc.apply_assignment(a);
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
  const bench::StepTiming t = bench::time_steps(*sim, o.warmup, o.steps);
  const std::size_t peak = bench::peak_resident_bytes();
  const double bytes_per_particle =
      peak > rss_before ? static_cast<double>(peak - rss_before) / static_cast<double>(t.particles) : 0.0;

  const std::string what = o.scene.empty() ? "dam_break" : o.scene;
  if (o.json) {
    nlohmann::json j = {
        {"scene", what},
        {"transport", o.scene.empty() ? bench::to_string(transport) : "scene"},
        {"concentration", o.scene.empty() ? o.concentration : "scene"},
        {"particles", t.particles},
        {"steps", t.steps},
        {"warmup_steps", o.warmup},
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
    std::cout << j.dump() << '\n';
    return 0;
  }
  std::printf("scene                  %s\n", what.c_str());
  if (o.scene.empty()) {
    std::printf("transport              %s\n", bench::to_string(transport).c_str());
    std::printf("pollutant              %s\n", o.concentration.c_str());
  }
  std::printf("particles              %zu\n", t.particles);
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
  return 0;
}

}  // namespace sphflood::cli
