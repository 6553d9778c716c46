// `sphflood ensemble`: the plan from the scene's [ensemble] keys, members.csv, the members run
// (serially or over MPI ranks), the reduction and ensemble_summary.json; --resume runs only the
// members that have not ended.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sphflood::ensemble {

struct EnsembleRequest {
  std::filesystem::path scene_file;        // the base scene (required unless resume)
  std::vector<std::string> assignments;    // --set key=value, after the file
  std::optional<std::int64_t> members, seed;  // --members, --seed (win over the scene)
  std::string out;                         // --out; empty: output.dir
  std::string threads;                     // --threads: run.threads of every member
  std::filesystem::path resume;            // non-empty: continue the ensemble in this folder
  bool overwrite = false;                  // replace an ensemble already in the folder
  bool quiet = false;
};

// Exit code when the ensemble was interrupted (as run::kExitInterrupted).
inline constexpr int kEnsembleInterrupted = 130;

// Runs the ensemble; returns 0 (completed, failed members recorded and excluded) or
// kEnsembleInterrupted. Bad input throws InputError before anything is written; no member
// completing throws NumericalError after ensemble_summary.json records why.
int run_ensemble(const EnsembleRequest& request);

// The FNV-1a 64-bit hash of a file's bytes as 16 hex digits (the scene a --resume must match).
std::string file_fingerprint(const std::filesystem::path& path);

}  // namespace sphflood::ensemble
