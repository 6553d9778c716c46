// Member hand-out: serial, or with MPI a dispatcher on rank 0 (a thread beside rank 0's own
// members) answering each rank's request with the next member number.
#include "sphflood/ensemble/member_farm.hpp"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <mutex>
#include <thread>

#ifdef SPHFLOOD_WITH_MPI
// The C API only: Open MPI's deprecated C++ bindings would need libmpi_cxx.
#define OMPI_SKIP_MPICXX 1
#define MPICH_SKIP_MPICXX 1
#include <mpi.h>
#endif

namespace sphflood::ensemble {

namespace {

// Set by mpirun (Open MPI), srun (PMIx / PMI) for each process it starts.
bool launched_by_mpi() {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK", "PMI_SIZE"})
    if (std::getenv(var)) return true;
  return false;
}

// The next member of `todo` to hand out, shared by rank 0's dispatcher and its own runs.
class Counter {
 public:
  explicit Counter(const std::vector<std::int64_t>& todo) : todo_(todo) {}
  std::int64_t take() {
    std::lock_guard lock(mutex_);
    if (stopped_ || next_ >= todo_.size()) return -1;
    return todo_[next_++];
  }
  void stop() {
    std::lock_guard lock(mutex_);
    stopped_ = true;
  }

 private:
  const std::vector<std::int64_t>& todo_;
  std::size_t next_ = 0;
  bool stopped_ = false;
  std::mutex mutex_;
};

#ifdef SPHFLOOD_WITH_MPI
constexpr int kTagRequest = 1, kTagMember = 2;

// Rank 0: answers requests until every other rank has been told there is nothing left. Polls
// with MPI_Iprobe and short sleeps, so it does not take a core from rank 0's own member.
void dispatch(Counter& counter, int size) {
  int finished = 0;
  while (finished < size - 1) {
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagRequest, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
      continue;
    }
    int dummy = 0;
    MPI_Recv(&dummy, 1, MPI_INT, status.MPI_SOURCE, kTagRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    long long member = counter.take();
    MPI_Send(&member, 1, MPI_LONG_LONG, status.MPI_SOURCE, kTagMember, MPI_COMM_WORLD);
    if (member < 0) ++finished;
  }
}
#endif

}  // namespace

bool MemberFarm::built_with_mpi() {
#ifdef SPHFLOOD_WITH_MPI
  return true;
#else
  return false;
#endif
}

MemberFarm::MemberFarm() {
#ifdef SPHFLOOD_WITH_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  started_ = true;
  threads_ok_ = provided >= MPI_THREAD_SERIALIZED;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_.rank);
  MPI_Comm_size(MPI_COMM_WORLD, &rank_.size);
#else
  (void)launched_by_mpi;
#endif
}

MemberFarm::~MemberFarm() {
#ifdef SPHFLOOD_WITH_MPI
  if (started_) MPI_Finalize();
#endif
}

int MemberFarm::share_setup_code(int code) const {
#ifdef SPHFLOOD_WITH_MPI
  if (distributed()) MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
#endif
  return code;
}

void MemberFarm::run(const std::vector<std::int64_t>& todo, const std::function<bool(std::int64_t)>& run_one) const {
  if (!distributed()) {
    for (const std::int64_t member : todo)
      if (!run_one(member)) return;
    return;
  }
#ifdef SPHFLOOD_WITH_MPI
  if (rank_.rank == 0) {
    Counter counter(todo);
    if (threads_ok_) {
      // Only the dispatcher thread calls MPI while members run (MPI_THREAD_SERIALIZED).
      std::thread dispatcher([&] { dispatch(counter, rank_.size); });
      for (std::int64_t member; (member = counter.take()) >= 0;)
        if (!run_one(member)) counter.stop();
      dispatcher.join();
    } else {
      dispatch(counter, rank_.size);  // no thread support: rank 0 only hands out
    }
  } else {
    bool stopped = false;
    for (;;) {
      int dummy = 0;
      long long member = -1;
      MPI_Send(&dummy, 1, MPI_INT, 0, kTagRequest, MPI_COMM_WORLD);
      MPI_Recv(&member, 1, MPI_LONG_LONG, 0, kTagMember, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      if (member < 0) break;
      // After an interrupt keep asking without running, so that rank 0's dispatcher hears the end.
      if (!stopped && !run_one(member)) stopped = true;
    }
  }
  MPI_Barrier(MPI_COMM_WORLD);
#endif
}

}  // namespace sphflood::ensemble
