// Independent jobs (files written at an output time) run side by side on the run's OpenMP
// threads, in order on one thread; the first job that failed has its exception rethrown once
// every job has finished, so no file is left half-written by a job still running.
#pragma once

#include <cstddef>
#include <exception>
#include <functional>
#include <vector>

namespace sphflood {

inline void run_jobs(const std::vector<std::function<void()>>& jobs) {
  std::vector<std::exception_ptr> errors(jobs.size());
  const auto n = static_cast<std::ptrdiff_t>(jobs.size());
#pragma omp parallel for schedule(dynamic, 1)
  for (std::ptrdiff_t k = 0; k < n; ++k) {
    try {
      jobs[static_cast<std::size_t>(k)]();
    } catch (...) {
      errors[static_cast<std::size_t>(k)] = std::current_exception();
    }
  }
  for (const auto& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace sphflood
