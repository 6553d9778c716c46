// One ensemble member through the forecast: its scene, its sources, its folder and its status.
#include "sphflood/ensemble/member_runner.hpp"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>

#include "../run/output_files.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/log.hpp"
#include "sphflood/run/forecast.hpp"

namespace sphflood::ensemble {

namespace fs = std::filesystem;

namespace {
std::string member_name(std::int64_t member) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "m%06lld", static_cast<long long>(member));
  return buf;
}
}  // namespace

fs::path member_dir(const fs::path& dir, std::int64_t member) { return dir / "members" / member_name(member); }

fs::path member_status_path(const fs::path& dir, std::int64_t member) {
  return dir / "members" / (member_name(member) + ".json");
}

scene::Scene member_scene(const EnsembleInputs& in, std::int64_t member) {
  scene::Scene sc = in.base;
  const std::string origin = "ensemble member " + std::to_string(member);
  const MemberValues& mv = in.values.at(static_cast<std::size_t>(member));
  for (std::size_t k = 0; k < in.plan.varied.size(); ++k) {
    const VariedKey& v = in.plan.varied[k];
    try {
      sc.set(v.key, value_text(v, mv.values[k]), origin);
    } catch (const InputError& e) {
      throw InputError("ensemble member " + std::to_string(member) + " drew " + v.key + " = " +
                       value_text(v, mv.values[k]) + ", which the scene refuses (" + e.what() +
                       "); narrow its distribution in ensemble.vary");
    }
  }
  sc.set("output.dir", member_dir(in.dir, member).string(), origin);
  if (!in.plan.member_snapshots)
    for (const char* key : {"output.snapshots", "output.particles", "output.quicklooks", "output.netcdf",
                            "output.qgis_project"})
      sc.set(key, "false", "ensemble (ensemble.member_snapshots = false)");
  return sc;
}

std::optional<std::vector<scene::SourceSpec>> member_sources(const EnsembleInputs& in, std::int64_t member) {
  if (!in.plan.moves_source()) return std::nullopt;
  if (in.sources.empty())
    throw InputError("ensemble.source_disc or source_polygon moves the first [[source]] of the scene, and the scene has none; add one");
  std::vector<scene::SourceSpec> sources = in.sources;
  scene::SourceSpec& s = sources.front();
  const Vec2 to = in.values.at(static_cast<std::size_t>(member)).source;
  if (s.shape == scene::SourceShape::kDisc) {
    s.centre = to;
  } else if (s.shape == scene::SourceShape::kPolygon) {
    Vec2 mean{0.0, 0.0};
    for (const Vec2& p : s.polygon) mean += p;
    mean /= static_cast<double>(s.polygon.size());
    for (Vec2& p : s.polygon) p += to - mean;
  } else {
    throw InputError("ensemble.source_disc or source_polygon: the first source (" + s.name + ") is a raster mask, which cannot be "
                     "moved; make it a disc or a polygon");
  }
  return sources;
}

std::optional<MemberStatus> run_member(const EnsembleInputs& in, std::int64_t member) {
  const auto start = std::chrono::steady_clock::now();
  MemberStatus st;
  st.member = member;
  run::ForecastRequest rq;
  rq.scene_file = in.scene_file;
  rq.overwrite = true;  // a member folder without a status is a run to redo
  rq.progress = false;
  try {
    rq.scene = member_scene(in, member);
    rq.sources = member_sources(in, member);
    const int code = run::run_forecast(rq);
    if (code == run::kExitInterrupted) return std::nullopt;
    st.status = "completed";
  } catch (const Error& e) {
    st.status = "failed";
    st.exit_code = static_cast<int>(e.code());
    st.reason = e.what();
  } catch (const std::exception& e) {
    // A bug in one member must not stop the other ranks' members (or hang rank 0's dispatcher).
    st.status = "failed";
    st.exit_code = 1;
    st.reason = std::string("internal error: ") + e.what() + " (please report this with the member's resolved scene)";
  }
  st.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  nlohmann::json j = {{"member", st.member}, {"status", st.status}, {"exit_code", st.exit_code},
                      {"reason", st.reason}, {"wall_time_s", st.wall_s}};
  fs::create_directories(member_status_path(in.dir, member).parent_path());
  run::detail::write_text_atomic(member_status_path(in.dir, member), j.dump(2) + "\n");
  return st;
}

std::optional<MemberStatus> read_member_status(const fs::path& dir, std::int64_t member) {
  std::ifstream f(member_status_path(dir, member));
  if (!f) return std::nullopt;
  nlohmann::json j;
  try {
    f >> j;
    MemberStatus st;
    st.member = j.at("member").get<std::int64_t>();
    st.status = j.at("status").get<std::string>();
    st.exit_code = j.at("exit_code").get<int>();
    st.reason = j.at("reason").get<std::string>();
    st.wall_s = j.at("wall_time_s").get<double>();
    return st;
  } catch (const std::exception&) {
    return std::nullopt;  // unreadable: run it again
  }
}

}  // namespace sphflood::ensemble
