// Cell grid build: validation, cell size from an h quantile, stable counting sort by cell.
#include "sphflood/neighbors/cell_grid.hpp"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "sphflood/core/error.hpp"

namespace sphflood::neighbors {

namespace {

// Cells always allowed on top of max_cells_per_particle * N, so small sets are never coarsened.
constexpr double kCellAllowance = 1024.0;
// Hard ceiling: cell indices are stored as Index and cell counts per axis as int.
constexpr double kMaxCells = static_cast<double>(std::numeric_limits<int>::max() - 1);
// Below this many particles the loops run on one thread: waking the team costs more.
constexpr std::size_t kMinParallel = 2048;

std::string describe(const char* name, std::size_t i, double value) {
  return std::string(name) + "[" + std::to_string(i) + "] = " + std::to_string(value);
}

// Names the first offending entry; only called once the parallel check has failed.
[[noreturn]] void throw_bad_input(std::span<const double> x, std::span<const double> y,
                                  std::span<const double> h, int dim) {
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!std::isfinite(x[i])) throw InputError("neighbour grid: " + describe("x", i, x[i]) +
                                               " is not finite; check the particle positions");
    if (dim == 2 && !std::isfinite(y[i]))
      throw InputError("neighbour grid: " + describe("y", i, y[i]) +
                       " is not finite; check the particle positions");
    if (!(h[i] > 0.0) || !std::isfinite(h[i]))
      throw InputError("neighbour grid: smoothing length " + describe("h", i, h[i]) +
                       " must be positive and finite; check the density/h solve");
  }
  throw InputError("neighbour grid: coordinate range too large to grid");
}

// The arguments' sizes and options; InputError naming the one that is wrong.
void check_arguments(std::span<const double> x, std::span<const double> y, std::span<const double> h, int dim,
                     const CellGridOptions& options) {
  if (dim != 1 && dim != 2)
    throw InputError("neighbour grid: dimension must be 1 or 2 (got " + std::to_string(dim) + ")");
  const std::size_t n = x.size();
  if (h.size() != n)
    throw InputError("neighbour grid: x and h have different sizes (" + std::to_string(n) +
                     " vs " + std::to_string(h.size()) + ")");
  if (dim == 2 && y.size() != n)
    throw InputError("neighbour grid: x and y have different sizes (" + std::to_string(n) +
                     " vs " + std::to_string(y.size()) + ")");
  if (dim == 1 && !y.empty() && y.size() != n)
    throw InputError("neighbour grid: in 1-D y must be empty or match x (" + std::to_string(n) +
                     " vs " + std::to_string(y.size()) + ")");
  if (n > CellGrid::kMaxParticles)
    throw InputError("neighbour grid: " + std::to_string(n) + " particles exceed the limit of " +
                     std::to_string(CellGrid::kMaxParticles));
  if (!(options.h_quantile >= 0.0 && options.h_quantile <= 1.0))
    throw InputError("neighbour grid: h_quantile must lie in [0, 1] (got " +
                     std::to_string(options.h_quantile) + ")");
  if (!(options.max_cells_per_particle >= 1.0))
    throw InputError("neighbour grid: max_cells_per_particle must be at least 1 (got " +
                     std::to_string(options.max_cells_per_particle) + ")");
}

// The particles' bounding box, checked finite (with every h positive) in one parallel sweep.
struct Bounds {
  double xmin, xmax, ymin, ymax;
};

Bounds checked_bounds(std::span<const double> x, std::span<const double> y, std::span<const double> h, int dim) {
  const std::size_t n = x.size();
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin;
  // In 1-D the y bounds stay 0 so that y0 is well defined.
  double ymin = dim == 2 ? xmin : 0.0, ymax = dim == 2 ? xmax : 0.0;
  bool bad = false;
#pragma omp parallel for reduction(min : xmin, ymin) reduction(max : xmax, ymax) \
    reduction(|| : bad) schedule(static) if (n >= kMinParallel)
  for (std::size_t i = 0; i < n; ++i) {
    bad = bad || !std::isfinite(x[i]) || !(h[i] > 0.0) || !std::isfinite(h[i]);
    xmin = std::min(xmin, x[i]);
    xmax = std::max(xmax, x[i]);
    if (dim == 2) {
      bad = bad || !std::isfinite(y[i]);
      ymin = std::min(ymin, y[i]);
      ymax = std::max(ymax, y[i]);
    }
  }
  if (bad || !std::isfinite(xmax - xmin) || !std::isfinite(ymax - ymin)) throw_bad_input(x, y, h, dim);
  return {xmin, xmax, ymin, ymax};
}

}  // namespace

void CellGrid::build(std::span<const double> x, std::span<const double> y,
                     std::span<const double> h, int dim, const CellGridOptions& options) {
  check_arguments(x, y, h, dim, options);
  const std::size_t n = x.size();
  dim_ = dim;
  order_.resize(n);
  sorted_cell_.resize(n);
  cell_of_.resize(n);
  sorted_x_.resize(n);
  sorted_h_.resize(n);
  sorted_y_.resize(dim == 2 ? n : 0);
  if (n == 0) {
    nx_ = ny_ = 1;
    h_ref_ = 0.0;
    cell_size_ = inv_cell_size_ = 1.0;
    x0_ = y0_ = 0.0;
    cell_start_.assign(2, 0);
    return;
  }
  const Bounds box = checked_bounds(x, y, h, dim);
  lay_out_cells(box.xmin, box.xmax, box.ymin, box.ymax, h, options);
  sort_by_cell(x, y);
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
  for (std::size_t k_sorted = 0; k_sorted < n; ++k_sorted) {
    const Index i = order_[k_sorted];
    sorted_cell_[k_sorted] = cell_of_[i];
    sorted_x_[k_sorted] = x[i];
    sorted_h_[k_sorted] = h[i];
    if (dim == 2) sorted_y_[k_sorted] = y[i];
  }
}

// Cell size 2 h_ref (h_ref the requested quantile of h), enlarged geometrically while the grid
// would exceed the cell budget; the grid's origin at the box's lower corner.
void CellGrid::lay_out_cells(double xmin, double xmax, double ymin, double ymax, std::span<const double> h,
                             const CellGridOptions& options) {
  const std::size_t n = h.size();
  const double extent_x = xmax - xmin, extent_y = ymax - ymin;
  // h_ref by selection, O(N) on average. The value of the k-th element does not depend on how
  // nth_element permutes, so h_ref is deterministic.
  scratch_h_.assign(h.begin(), h.end());
  const auto k = static_cast<std::size_t>(options.h_quantile * static_cast<double>(n - 1));
  std::nth_element(scratch_h_.begin(), scratch_h_.begin() + static_cast<std::ptrdiff_t>(k),
                   scratch_h_.end());
  h_ref_ = scratch_h_[k];
  const double budget = std::min(
      kMaxCells, options.max_cells_per_particle * static_cast<double>(n) + kCellAllowance);
  double s = 2.0 * h_ref_;
  double cells_x = 1.0, cells_y = 1.0;
  for (;;) {
    const double inv = 1.0 / s;
    cells_x = std::floor(extent_x * inv) + 1.0;
    cells_y = dim_ == 2 ? std::floor(extent_y * inv) + 1.0 : 1.0;
    const double cells = cells_x * cells_y;
    if (cells <= budget) break;
    if (!std::isfinite(cells)) {
      // h_ref is negligible against the extent: restart from a grid of about one cell.
      s = std::max(extent_x, extent_y);
      continue;
    }
    const double ratio = cells / budget;
    s *= 1.0625 * (dim_ == 2 ? std::sqrt(ratio) : ratio);
  }
  cell_size_ = s;
  inv_cell_size_ = 1.0 / s;
  x0_ = xmin;
  y0_ = ymin;
  nx_ = static_cast<int>(cells_x);
  ny_ = static_cast<int>(cells_y);
}

// Counting sort, stable: every thread counts a contiguous block of particles into its own
// histogram; the start of (cell c, thread t) is the number of particles in cells before c
// plus those of cell c in the blocks before t; each thread then scatters its block in
// ascending i. That is exactly the order of one serial pass, for any thread count. The
// prefix runs in parallel too: each thread sums, then numbers, one contiguous range of cells.
void CellGrid::sort_by_cell(std::span<const double> x, std::span<const double> y) {
  const std::size_t n = x.size();
  const std::size_t cells = cell_count();
  const int dim = dim_;
  cell_start_.resize(cells + 1);
  cell_start_[cells] = static_cast<Index>(n);
#pragma omp parallel if (n >= kMinParallel)
  {
    const auto threads = static_cast<std::size_t>(omp_get_num_threads());
    const auto t = static_cast<std::size_t>(omp_get_thread_num());
    const std::size_t lo = n * t / threads, hi = n * (t + 1) / threads;
    const std::size_t c_lo = cells * t / threads, c_hi = cells * (t + 1) / threads;
#pragma omp single
    {
      cursor_.resize(threads * cells);
      range_total_.resize(threads + 1);
    }
    Index* const mine = cursor_.data() + t * cells;
    std::fill(mine, mine + cells, Index{0});
    for (std::size_t i = lo; i < hi; ++i) {
      cell_of_[i] = static_cast<Index>(cell_index(cell_x(x[i]), dim == 2 ? cell_y(y[i]) : 0));
      ++mine[cell_of_[i]];
    }
#pragma omp barrier
    Index total = 0;
    for (std::size_t c = c_lo; c < c_hi; ++c)
      for (std::size_t b = 0; b < threads; ++b) total += cursor_[b * cells + c];
    range_total_[t + 1] = total;
#pragma omp barrier
#pragma omp single
    {
      range_total_[0] = 0;
      for (std::size_t b = 0; b < threads; ++b) range_total_[b + 1] += range_total_[b];
    }
    Index running = range_total_[t];
    for (std::size_t c = c_lo; c < c_hi; ++c) {
      cell_start_[c] = running;
      for (std::size_t b = 0; b < threads; ++b) {
        const Index count = cursor_[b * cells + c];
        cursor_[b * cells + c] = running;
        running += count;
      }
    }
#pragma omp barrier
    for (std::size_t i = lo; i < hi; ++i) order_[mine[cell_of_[i]]++] = static_cast<Index>(i);
  }
}

}  // namespace sphflood::neighbors
