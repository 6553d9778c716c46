// One ensemble member: the base scene with the member's drawn values, run through the forecast
// (run::run_forecast) into its own folder, and its outcome recorded beside it.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sphflood/ensemble/sampling.hpp"
#include "sphflood/scene/scene.hpp"
#include "sphflood/scene/sources.hpp"

namespace sphflood::ensemble {

// What every member shares.
struct EnsembleInputs {
  scene::Scene base;                        // resolved: defaults < scene file < --set
  std::filesystem::path scene_file;         // its [[source]], [[receptor]], ... tables
  std::vector<scene::SourceSpec> sources;   // the scene file's sources (moved per member)
  EnsemblePlan plan;
  std::vector<MemberValues> values;         // per member, from sample_members
  std::filesystem::path dir;                // the ensemble folder
};

// How a member ended: "completed", or "failed" with the exit code (3 numerical, 2 input) and why.
struct MemberStatus {
  std::int64_t member = 0;
  std::string status;
  int exit_code = 0;
  std::string reason;
  double wall_s = 0.0;
};

// DIR/members/m000007: the member's forecast folder; DIR/members/m000007.json: its status,
// written (atomically) only when the member has ended, so a missing one means "still to run".
std::filesystem::path member_dir(const std::filesystem::path& dir, std::int64_t member);
std::filesystem::path member_status_path(const std::filesystem::path& dir, std::int64_t member);

// The member's scene: the base with its varied keys set (origin "ensemble member N"), its
// output folder, and the snapshot outputs off unless ensemble.member_snapshots. InputError
// naming the member, key and value when a draw is outside the key's range.
scene::Scene member_scene(const EnsembleInputs& in, std::int64_t member);

// The member's sources: the scene's, the first moved to the drawn point (a disc's centre, a
// polygon's vertex mean); empty optional when the source position is not varied.
std::optional<std::vector<scene::SourceSpec>> member_sources(const EnsembleInputs& in, std::int64_t member);

// Runs the member and writes its status file. A numerical failure (exit 3), an input the
// member's values made bad (exit 2) or an internal error (1) is a "failed" status, not an
// exception; an interrupted
// member (SIGINT) writes no status and returns nullopt (rerun it whole on --resume).
std::optional<MemberStatus> run_member(const EnsembleInputs& in, std::int64_t member);

// The recorded status of a member, or nullopt when it has not ended.
std::optional<MemberStatus> read_member_status(const std::filesystem::path& dir, std::int64_t member);

}  // namespace sphflood::ensemble
