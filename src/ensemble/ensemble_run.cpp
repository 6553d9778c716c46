// `sphflood ensemble` from request to summary: plan, folder, members, reduction, record.
#include "sphflood/ensemble/ensemble_run.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "../run/output_files.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/core/version.hpp"
#include "sphflood/ensemble/member_farm.hpp"
#include "sphflood/ensemble/member_runner.hpp"
#include "sphflood/ensemble/reduction.hpp"

namespace sphflood::ensemble {

namespace fs = std::filesystem;
using nlohmann::json;

std::string file_fingerprint(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read the scene file '" + path.string() + "'");
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (std::istreambuf_iterator<char> it(in), end; it != end; ++it) {
    h ^= static_cast<unsigned char>(*it);
    h *= 0x100000001b3ull;
  }
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

const char* distribution_name(Distribution d) {
  switch (d) {
    case Distribution::kUniform: return "uniform";
    case Distribution::kNormal: return "normal";
    case Distribution::kLognormal: return "lognormal";
    case Distribution::kChoice: return "choice";
  }
  return "";
}

std::string exact(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// --resume: the request the ensemble was started with, from DIR/ensemble.json, checked against
// the scene file as it is now.
EnsembleRequest resumed_request(const EnsembleRequest& rq) {
  const fs::path record = rq.resume / "ensemble.json";
  std::ifstream in(record);
  if (!in) throw InputError("--resume " + rq.resume.string() + ": no ensemble.json there (not an ensemble folder)");
  json j;
  try {
    in >> j;
  } catch (const std::exception& e) {
    throw InputError(record.string() + " is not valid JSON (" + e.what() + ")");
  }
  EnsembleRequest r = rq;
  r.scene_file = j.at("scene").get<std::string>();
  r.assignments = j.at("assignments").get<std::vector<std::string>>();
  r.members = j.at("members").get<std::int64_t>();
  r.seed = j.at("seed").get<std::int64_t>();
  r.out = rq.resume.string();
  if (j.contains("threads")) r.threads = j.at("threads").get<std::string>();
  if (file_fingerprint(r.scene_file) != j.at("scene_fingerprint").get<std::string>())
    throw InputError("--resume " + rq.resume.string() + ": the scene " + r.scene_file.string() +
                     " changed since the ensemble started; its members would not be one ensemble. Restore it, or "
                     "start a new ensemble in another --out");
  return r;
}

// The shared inputs: the base scene resolved, the plan drawn, every member's scene checked.
EnsembleInputs prepare_inputs(const EnsembleRequest& rq) {
  if (rq.scene_file.empty()) throw InputError("sphflood ensemble needs --scene FILE (the base scene)");
  EnsembleInputs in;
  in.scene_file = fs::absolute(rq.scene_file);
  in.base.load_file(in.scene_file);
  for (const auto& a : rq.assignments) in.base.apply_assignment(a);
  if (rq.members) in.base.set("ensemble.members", std::to_string(*rq.members), "--members");
  if (rq.seed) in.base.set("ensemble.seed", std::to_string(*rq.seed), "--seed");
  if (!rq.out.empty()) in.base.set("output.dir", rq.out, "--out");
  if (!rq.threads.empty()) in.base.set("run.threads", rq.threads, "--threads");
  in.dir = in.base.string("output.dir");
  in.plan = parse_plan(in.base);
  in.values = sample_members(in.plan);
  in.sources = scene::load_sources(in.scene_file);
  // Every draw is checked against its key's range before anything runs.
  for (std::int64_t i = 0; i < in.plan.members; ++i) {
    (void)member_scene(in, i);
    (void)member_sources(in, i);
  }
  return in;
}

std::string members_csv(const EnsembleInputs& in) {
  std::ostringstream out;
  out << "member";
  for (const auto& v : in.plan.varied) out << ',' << v.key;
  if (in.plan.moves_source()) out << ",source_x,source_y";
  out << ",status,exit_code,wall_time_s\n";
  for (std::int64_t i = 0; i < in.plan.members; ++i) {
    const MemberValues& mv = in.values[static_cast<std::size_t>(i)];
    out << i;
    for (std::size_t k = 0; k < in.plan.varied.size(); ++k) out << ',' << value_text(in.plan.varied[k], mv.values[k]);
    if (in.plan.moves_source()) out << ',' << exact(mv.source.x()) << ',' << exact(mv.source.y());
    const auto st = read_member_status(in.dir, i);
    if (st)
      out << ',' << st->status << ',' << st->exit_code << ',' << text::format_number(st->wall_s, 6) << '\n';
    else
      out << ",pending,,\n";
  }
  return out.str();
}

// A new ensemble folder: refused when it holds one (unless overwrite), then ensemble.json.
void prepare_folder(const EnsembleInputs& in, const EnsembleRequest& rq) {
  if (fs::exists(in.dir / "ensemble.json") && rq.resume.empty()) {
    if (!rq.overwrite)
      throw InputError("output folder '" + in.dir.string() + "' already holds an ensemble (ensemble.json): choose "
                       "another --out, pass --overwrite, or --resume it");
    fs::remove_all(in.dir / "members");
  }
  fs::create_directories(in.dir / "members");
  if (rq.resume.empty()) {
    json j = {{"sphflood_version", kVersion},   {"scene", in.scene_file.string()},
              {"scene_fingerprint", file_fingerprint(in.scene_file)}, {"assignments", rq.assignments},
              {"members", in.plan.members},     {"seed", static_cast<std::int64_t>(in.plan.seed)},
              {"threads", rq.threads}};
    run::detail::write_text_atomic(in.dir / "ensemble.json", j.dump(2) + "\n");
  }
  run::detail::write_text_atomic(in.dir / "members.csv", members_csv(in));
}

json plan_record(const EnsemblePlan& plan) {
  json varied = json::array();
  for (const auto& v : plan.varied)
    varied.push_back({{"key", v.key}, {"distribution", distribution_name(v.distribution)}, {"parameters", v.params}});
  json j = {{"members", plan.members},
            {"seed", static_cast<std::int64_t>(plan.seed)},
            {"sampling", plan.sampling == Sampling::kMonteCarlo ? "monte_carlo" : "latin_hypercube"},
            {"varied", varied},
            {"depth_thresholds_m", plan.depth_thresholds},
            {"concentration_thresholds_kg_m3", plan.concentration_thresholds}};
  if (plan.source_disc)
    j["source_disc"] = {{"x", plan.disc_centre.x()}, {"y", plan.disc_centre.y()}, {"radius", plan.disc_radius}};
  if (!plan.source_polygon.empty()) {
    json vertices = json::array();
    for (const Vec2& v : plan.source_polygon) vertices.push_back({v.x(), v.y()});
    j["source_polygon"] = vertices;
  }
  return j;
}

// Runs the members of `todo` (on this rank, or as the farm hands them out); false when a member
// was interrupted.
bool run_members(const EnsembleInputs& in, const MemberFarm& farm, const std::vector<std::int64_t>& todo) {
  bool interrupted = false;
  const log::Level level = log::level();
  farm.run(todo, [&](std::int64_t member) {
    // The member's own log lines only when something is wrong; the ensemble prints one per member.
    log::set_level(std::max(level, log::Level::kWarning));
    const auto st = run_member(in, member);
    log::set_level(level);
    if (!st) {
      interrupted = true;
      return false;
    }
    const std::string where = farm.distributed() ? " (rank " + std::to_string(farm.rank().rank) + ")" : "";
    if (st->status == "completed")
      log::info("member " + std::to_string(member) + where + " completed in " + text::format_number(st->wall_s, 4) + " s");
    else
      log::warning("member " + std::to_string(member) + where + " failed (exit " + std::to_string(st->exit_code) +
                   "), excluded: " + st->reason);
    return true;
  });
  return !interrupted;
}

// Every member's recorded outcome: the completed ones (ascending), the failed ones with why,
// the count still missing and the members' wall time over all sessions.
struct Outcomes {
  std::vector<std::int64_t> done;
  json failed = json::array();
  std::int64_t missing = 0;
  double member_wall = 0.0;
};

Outcomes collect_outcomes(const EnsembleInputs& in) {
  Outcomes o;
  for (std::int64_t i = 0; i < in.plan.members; ++i) {
    const auto st = read_member_status(in.dir, i);
    if (!st) {
      ++o.missing;
      continue;
    }
    o.member_wall += st->wall_s;
    if (st->status == "completed")
      o.done.push_back(i);
    else
      o.failed.push_back({{"member", i}, {"exit_code", st->exit_code}, {"reason", st->reason}});
  }
  return o;
}

json maps_record(const ReductionResult& red) {
  json maps = json::array();
  for (const auto& m : red.maps)
    maps.push_back({{"file", m.file},
                    {"field", m.field},
                    {"threshold", m.threshold},
                    {"max_probability", m.max_p},
                    {"cell", {{"col", m.col}, {"row", m.row}, {"x", m.x}, {"y", m.y}}},
                    {"standard_error", m.standard_error}});
  return maps;
}

// Rank 0 after the members: members.csv, the maps of the completed members, ensemble_summary.json.
int finish(const EnsembleInputs& in, const MemberFarm& farm, bool interrupted,
           std::chrono::steady_clock::time_point start) {
  const Outcomes o = collect_outcomes(in);
  run::detail::write_text_atomic(in.dir / "members.csv", members_csv(in));
  json summary = {{"sphflood_version", kVersion},       {"scene", in.scene_file.string()},
                  {"plan", plan_record(in.plan)},       {"ranks", farm.rank().size},
                  {"members_done", o.done.size()},      {"members_failed", o.failed},
                  {"members_missing", o.missing},       {"member_wall_time_s_total", o.member_wall}};
  const auto write = [&](const char* status) {
    summary["status"] = status;
    summary["wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    run::detail::write_text_atomic(in.dir / "ensemble_summary.json", summary.dump(2) + "\n");
  };
  if (interrupted || o.missing > 0) {
    write("interrupted");
    log::warning("ensemble interrupted with " + std::to_string(o.missing) + " member(s) still to run; continue with: "
                 "sphflood ensemble --resume " + in.dir.string());
    return kEnsembleInterrupted;
  }
  if (o.done.empty()) {
    summary["reason"] = "no member completed";
    write("failed");
    throw NumericalError("no ensemble member completed (" + std::to_string(o.failed.size()) +
                         " failed; members.csv and ensemble_summary.json say why)");
  }
  const auto reduce_start = std::chrono::steady_clock::now();
  const ReductionResult red = reduce_members(in.dir, o.done, in.plan);
  summary["reduction_wall_time_s"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - reduce_start).count();
  summary["probability_maps"] = maps_record(red);
  summary["files"] = red.files;
  summary["reduction_rows_per_block"] = red.rows_per_block;
  write("completed");
  log::info("ensemble completed: " + std::to_string(o.done.size()) + " members, " + std::to_string(o.failed.size()) +
            " failed; maps in " + in.dir.string());
  return 0;
}

}  // namespace

int run_ensemble(const EnsembleRequest& request) {
  const auto start = std::chrono::steady_clock::now();
  const MemberFarm farm;
  const bool root = farm.rank().rank == 0;
  const EnsembleRequest rq = request.resume.empty() ? request : resumed_request(request);
  const EnsembleInputs in = prepare_inputs(rq);
  // Rank 0 alone touches the folder; the others wait for its verdict.
  int setup = 0;
  std::string setup_error;
  if (root) try {
      prepare_folder(in, rq);
    } catch (const InputError& e) {
      setup = static_cast<int>(ExitCode::kBadInput);
      setup_error = e.what();
    }
  if (farm.share_setup_code(setup) != 0)
    throw InputError(root ? setup_error : "rank 0 refused the ensemble folder (its message says why)");

  std::vector<std::int64_t> todo;
  for (std::int64_t i = 0; i < in.plan.members; ++i)
    if (!read_member_status(in.dir, i)) todo.push_back(i);
  if (root)
    log::info("ensemble of " + std::to_string(in.plan.members) + " members in " + in.dir.string() + ": " +
              std::to_string(todo.size()) + " to run on " + std::to_string(farm.rank().size) + " rank(s)");
  const bool interrupted = !run_members(in, farm, todo);
  if (!root) return interrupted ? kEnsembleInterrupted : 0;
  return finish(in, farm, interrupted, start);
}

}  // namespace sphflood::ensemble
