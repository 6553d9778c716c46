// Handing out ensemble members: one after another in this process, or over MPI ranks with rank 0
// giving out member numbers on request (dynamic: a rank that finishes early takes the next).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

namespace sphflood::ensemble {

// The process's place in the run: rank 0 of 1 without MPI or when not started by mpirun/srun.
struct FarmRank {
  int rank = 0;
  int size = 1;
};

// Starts MPI when the build has it and the process was launched by mpirun or srun (their
// environment variables say so); otherwise does nothing. Finalizes in the destructor.
class MemberFarm {
 public:
  MemberFarm();
  ~MemberFarm();
  MemberFarm(const MemberFarm&) = delete;
  MemberFarm& operator=(const MemberFarm&) = delete;

  FarmRank rank() const { return rank_; }
  bool distributed() const { return rank_.size > 1; }

  // Rank 0's verdict on the set-up, sent to every rank: ok, or the exit code they stop with.
  int share_setup_code(int code) const;

  // Runs `run_one(member)` for each member of `todo` on some rank, each exactly once, in
  // ascending order of hand-out. `run_one` returns false to stop handing out (interrupt).
  // Returns when every rank has finished its last member.
  void run(const std::vector<std::int64_t>& todo, const std::function<bool(std::int64_t)>& run_one) const;

  // Whether the build has MPI.
  static bool built_with_mpi();

 private:
  FarmRank rank_;
  bool started_ = false;
  bool threads_ok_ = false;  // MPI_THREAD_SERIALIZED: rank 0 may run members beside its dispatcher
};

}  // namespace sphflood::ensemble
