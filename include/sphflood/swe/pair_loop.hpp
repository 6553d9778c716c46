// The pair-interaction layer, its rows: how every pair pass (density, Omega, gradients, forces,
// diffusion) shares its rows out among the threads with a scratch per thread, what its filters
// read, and the pairs the force pass keeps for the diffusion. The filters and the pairs'
// geometry: swe/pair_geometry.hpp.
#pragma once

#include <omp.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "sphflood/core/row_split.hpp"
#include "sphflood/neighbors/cell_grid.hpp"

namespace sphflood::swe {

// Below this many particles the loops run on one thread: a parallel region costs more than
// it saves, and on a loaded machine waiting threads can cost far more.
inline constexpr std::size_t kParallelMin = 1024;

// Rows per claim of the pair loops, which share their rows out by RowSplit (core/row_split.hpp):
// each thread works through a contiguous block of its own and steals from the others' backs
// when it is done, so that the faster of two unequal cores takes more rows. 2048 and 256
// measured alike (the claims of one thread are consecutive either way).
inline constexpr std::size_t kRowsPerTask = 2048;

// The share-out of a pair loop over `rows` rows for the team of `#pragma omp parallel if
// (rows > kParallelMin)`: one block per thread of that team, claims of kRowsPerTask rows.
RowSplit pair_loop_split(std::size_t rows);

// body(i, scratch) for every row i < rows, the rows shared out by RowSplit; each thread passes
// its own Scratch, kept from call to call (it grows to the longest row, then stays). Which
// thread takes a row never changes the row's result.
template <typename Scratch, typename Body>
void for_each_row(std::size_t rows, Body&& body) {
  RowSplit split = pair_loop_split(rows);
#pragma omp parallel if (rows > kParallelMin)
  {
    static thread_local Scratch scratch;
    const int thread = omp_get_thread_num();
    for (std::size_t i0 = 0, i1 = 0; split.next(thread, i0, i1);)
      for (std::size_t i = i0; i < i1; ++i) body(i, scratch);
  }
}

// As above with per-thread totals: body(i, scratch, mine) adds row i to its thread's Totals
// (value-initialised), which are then merged into `totals` by totals.merge(mine). The merge
// must not depend on its order (counts, maxima, flags).
template <typename Scratch, typename Totals, typename Body>
void for_each_row(std::size_t rows, Totals& totals, Body&& body) {
  RowSplit split = pair_loop_split(rows);
#pragma omp parallel if (rows > kParallelMin)
  {
    static thread_local Scratch scratch;
    Totals mine{};
    const int thread = omp_get_thread_num();
    for (std::size_t i0 = 0, i1 = 0; split.next(thread, i0, i1);)
      for (std::size_t i = i0; i < i1; ++i) body(i, scratch, mine);
#pragma omp critical(sphflood_pair_loop_totals)
    totals.merge(mine);
  }
}

// A pass without scratch.
struct NoScratch {};

// What the support filters read: the rows' positions and smoothing lengths, their kernel
// factors 1/h and sigma / h^(d+1), and the CSR neighbour candidates.
struct PairInputs {
  const double* x;
  const double* y;
  const double* h;
  const double* inv_h;
  const double* dw_scale;
  const std::size_t* offsets;
  const neighbors::Index* pairs;
  // Private wall ghosts of fluid row i: ghost_x/y[ghost_offsets[i] .. [i + 1]).
  const double* ghost_x;
  const double* ghost_y;
  const std::size_t* ghost_offsets;
};

// Every fluid row's candidates within either support and each pair's mean kernel-gradient
// factor 0.5 (W'(r, h_i) + W'(r, h_j)) / r (<= 0; the mean of the two kernels' gradients is that
// factor times x_i - x_j), at the slots of the CSR neighbour lists: row i's at [offsets[i],
// offsets[i] + count[i]). The force pass fills them when they are kept, so that pollutant
// diffusion works on the same pairs without finding them or evaluating the kernels again.
struct SupportPairsView {
  std::span<const neighbors::Index> index;
  std::span<const std::uint32_t> count;
  std::span<const double> gradient;
};

class SupportPairs {
 public:
  // Room for `rows` rows and `entries` candidate slots; 1/8 headroom when the slots grow (the
  // candidate count creeps up as the water spreads, and a doubling would copy and first-touch
  // them again).
  void fit(std::size_t rows, std::size_t entries) {
    if (index_.capacity() < entries) index_.reserve(entries + entries / 8);
    if (gradient_.capacity() < entries) gradient_.reserve(entries + entries / 8);
    index_.resize(entries);
    gradient_.resize(entries);
    count_.resize(rows);
  }
  void clear() { count_.clear(); }
  SupportPairsView view() const { return {index_, count_, gradient_}; }
  neighbors::Index* index(std::size_t slot) { return index_.data() + slot; }
  double* gradient(std::size_t slot) { return gradient_.data() + slot; }
  void set_count(std::size_t row, std::size_t count) { count_[row] = static_cast<std::uint32_t>(count); }

 private:
  std::vector<neighbors::Index> index_;
  std::vector<std::uint32_t> count_;
  std::vector<double> gradient_;
};

}  // namespace sphflood::swe
