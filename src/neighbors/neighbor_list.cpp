// Neighbour list build: per-particle support boxes, reverse search from wide particles, CSR.
#include "sphflood/neighbors/neighbor_list.hpp"

#include <algorithm>

#include "sphflood/core/error.hpp"

namespace sphflood::neighbors {

namespace {

// Support boxes are widened by this relative amount. An accepted pair only guarantees
// |x_i - x_j| < 2h (1 + 3 eps) because r^2 is rounded, so a box of exactly 2h could miss it;
// 1e-12 is far above that and changes the box only when its edge lies within 1e-12 2h of a
// cell boundary. Rounding of x_i +- reach cannot lose a particle: rounding is monotone and
// x_j is a double, and CellGrid::cell_x is monotone.
constexpr double kBoxSlack = 1.0 + 1e-12;

// Below this many particles the build runs on one thread: waking the team costs more than
// the work (and much more on an oversubscribed machine, where spinning threads get parked).
constexpr std::size_t kMinParallel = 2048;

// Inclusive range of cells [x0, x1] x [y0, y1].
struct Box {
  int x0, x1, y0, y1;
  bool contains(int cx, int cy) const { return cx >= x0 && cx <= x1 && cy >= y0 && cy <= y1; }
  bool contains(const Box& b) const {
    return b.x0 >= x0 && b.x1 <= x1 && b.y0 >= y0 && b.y1 <= y1;
  }
};

// The grid's cell-order arrays and the geometric tests on them; k and m are cell-order
// positions, never original indices.
template <int Dim>
class Search {
 public:
  Search(const CellGrid& grid, NeighborCriterion criterion)
      : grid_(grid),
        criterion_(criterion),
        x_(grid.sorted_x()),
        y_(grid.sorted_y()),
        h_(grid.sorted_h()),
        cell_(grid.sorted_cell()),
        start_(grid.cell_start()),
        nx_(grid.cells_x()),
        ny_(grid.cells_y()) {}

  // Pair test, symmetric in (k, m) bit for bit in symmetric mode: (a - b)^2 == (b - a)^2.
  bool accept(std::size_t k, std::size_t m) const {
    const double dx = x_[k] - x_[m];
    double r2 = dx * dx;
    if constexpr (Dim == 2) {
      const double dy = y_[k] - y_[m];
      r2 += dy * dy;
    }
    const double radius = pair_radius(criterion_, h_[k], h_[m]);
    return r2 < radius * radius;
  }

  int cell_x(std::size_t k) const { return static_cast<int>(cell_[k] % static_cast<Index>(nx_)); }
  int cell_y(std::size_t k) const { return static_cast<int>(cell_[k] / static_cast<Index>(nx_)); }

  // Cells touched by [x_k - 2h_k, x_k + 2h_k]^d (widened by kBoxSlack): every j with
  // r_kj < 2 h_k lies in them.
  Box support_box(std::size_t k) const {
    const double reach = 2.0 * h_[k] * kBoxSlack;
    Box b{grid_.cell_x(x_[k] - reach), grid_.cell_x(x_[k] + reach), 0, 0};
    if constexpr (Dim == 2) {
      b.y0 = grid_.cell_y(y_[k] - reach);
      b.y1 = grid_.cell_y(y_[k] + reach);
    }
    return b;
  }

  // k's cell and the cells adjacent to it. Adjacency is symmetric: j is in i's block exactly
  // when i is in j's.
  Box block(std::size_t k) const {
    const int cx = cell_x(k), cy = cell_y(k);
    return Box{std::max(cx - 1, 0), std::min(cx + 1, nx_ - 1), std::max(cy - 1, 0),
               std::min(cy + 1, ny_ - 1)};
  }

  // Cells k's own scan visits. Gather: its support box. Symmetric: the bounding box of its
  // support box and its block, so that every j with h_j <= h_ref that reaches k is seen.
  Box scanned(std::size_t k) const {
    const Box s = support_box(k);
    if (criterion_ == NeighborCriterion::kGather) return s;
    const Box b = block(k);
    return Box{std::min(s.x0, b.x0), std::max(s.x1, b.x1), std::min(s.y0, b.y0),
               std::max(s.y1, b.y1)};
  }

  // A particle whose support box leaves its block: some particle i may be reached by it
  // without i's scan visiting its cell.
  bool wide(std::size_t k) const { return !block(k).contains(support_box(k)); }

  // Calls f(m) for every m != k in the scanned cells with accept(k, m). In a row of the grid
  // the cells [x0, x1] are consecutive in cell order, so each row is one contiguous range.
  template <class F>
  void for_each_forward(std::size_t k, F&& f) const {
    const Box b = scanned(k);
    for (int cy = b.y0; cy <= b.y1; ++cy) {
      const std::size_t row = static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_);
      for (std::size_t m = start_[row + static_cast<std::size_t>(b.x0)];
           m < start_[row + static_cast<std::size_t>(b.x1) + 1]; ++m)
        if (m != k && accept(k, m)) f(m);
    }
  }

  // For a wide particle k: calls f(m) for every m that accepts k but whose own scan does not
  // visit k's cell. Such m lie in k's support box outside k's block, so only that part is
  // searched (a row inside the block's rows is split into the parts left and right of it).
  template <class F>
  void for_each_reverse(std::size_t k, F&& f) const {
    const Box s = support_box(k), b = block(k);
    const int kx = cell_x(k), ky = cell_y(k);
    const auto visit = [&](std::size_t row, int x0, int x1) {
      if (x0 > x1) return;
      for (std::size_t m = start_[row + static_cast<std::size_t>(x0)];
           m < start_[row + static_cast<std::size_t>(x1) + 1]; ++m)
        if (accept(k, m) && !scanned(m).contains(kx, ky)) f(m);
    };
    for (int cy = s.y0; cy <= s.y1; ++cy) {
      const std::size_t row = static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_);
      if (cy < b.y0 || cy > b.y1) {
        visit(row, s.x0, s.x1);
      } else {
        visit(row, s.x0, std::min(s.x1, b.x0 - 1));
        visit(row, std::max(s.x0, b.x1 + 1), s.x1);
      }
    }
  }

 private:
  const CellGrid& grid_;
  NeighborCriterion criterion_;
  std::span<const double> x_, y_, h_;
  std::span<const Index> cell_, start_;
  int nx_, ny_;
};

}  // namespace

NeighborCriterion neighbor_criterion_from_name(const std::string& name) {
  if (name == "symmetric") return NeighborCriterion::kSymmetric;
  if (name == "gather") return NeighborCriterion::kGather;
  throw InputError("unknown neighbour criterion '" + name + "': use \"symmetric\" or \"gather\"");
}

std::string to_string(NeighborCriterion criterion) {
  return criterion == NeighborCriterion::kSymmetric ? "symmetric" : "gather";
}

void NeighborList::build(const CellGrid& grid, NeighborCriterion criterion) {
  criterion_ = criterion;
  if (grid.dim() == 1)
    build_impl<1>(grid);
  else
    build_impl<2>(grid);
}

template <int Dim>
void NeighborList::build_impl(const CellGrid& grid) {
  const Search<Dim> search(grid, criterion_);
  const std::span<const Index> order = grid.order();
  const std::size_t n = grid.particle_count();

  forward_count_.resize(n);
  reverse_count_.assign(n, 0);
  offsets_.resize(n + 1);

  // Wide particles (symmetric mode only), in cell order so the list is deterministic.
  wide_.clear();
  if (criterion_ == NeighborCriterion::kSymmetric)
    for (std::size_t k = 0; k < n; ++k)
      if (search.wide(k)) wide_.push_back(static_cast<Index>(k));
  const std::size_t wide_count = wide_.size();

  // Pass 1: count. Dynamic scheduling because one huge-h particle can cost as much as
  // thousands of ordinary ones. Iterating in cell order keeps the scanned cells in cache.
#pragma omp parallel for schedule(dynamic, 64) if (n >= kMinParallel)
  for (std::size_t k = 0; k < n; ++k) {
    Index count = 0;
    search.for_each_forward(k, [&count](std::size_t) { ++count; });
    forward_count_[order[k]] = count;
  }
#pragma omp parallel for schedule(dynamic, 16) if (n >= kMinParallel)
  for (std::size_t w = 0; w < wide_count; ++w) {
    search.for_each_reverse(wide_[w], [&](std::size_t m) {
      Index& slot = reverse_count_[order[m]];
#pragma omp atomic
      ++slot;
    });
  }

  offsets_[0] = 0;
  max_neighbors_ = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t count = std::size_t{forward_count_[i]} + reverse_count_[i];
    offsets_[i + 1] = offsets_[i] + count;
    max_neighbors_ = std::max(max_neighbors_, count);
  }
  const std::size_t total = offsets_[n];
  // Grow with some headroom so that a slowly rising pair count does not reallocate every step.
  if (total > indices_.capacity()) indices_.reserve(total + total / 8);
  indices_.resize(total);

  // Pass 2: fill. Forward entries go first in each segment, at fixed positions; reverse
  // entries take the remaining slots in whatever order the threads reach them (counting the
  // per-particle counter back down to zero), which the sort below makes irrelevant.
#pragma omp parallel for schedule(dynamic, 64) if (n >= kMinParallel)
  for (std::size_t k = 0; k < n; ++k) {
    Index* out = indices_.data() + offsets_[order[k]];
    search.for_each_forward(k, [&](std::size_t m) { *out++ = order[m]; });
  }
#pragma omp parallel for schedule(dynamic, 16) if (n >= kMinParallel)
  for (std::size_t w = 0; w < wide_count; ++w) {
    const Index j = order[wide_[w]];
    search.for_each_reverse(wide_[w], [&](std::size_t m) {
      const Index i = order[m];
      Index& remaining = reverse_count_[i];
      Index slot;
#pragma omp atomic capture
      slot = --remaining;
      indices_[offsets_[i] + forward_count_[i] + slot] = j;
    });
  }

  // Ascending order makes the lists independent of the thread count and scan order, and
  // gives the solver monotone memory access over j.
#pragma omp parallel for schedule(dynamic, 256) if (n >= kMinParallel)
  for (std::size_t i = 0; i < n; ++i)
    std::sort(indices_.begin() + static_cast<std::ptrdiff_t>(offsets_[i]),
              indices_.begin() + static_cast<std::ptrdiff_t>(offsets_[i + 1]));
}

}  // namespace sphflood::neighbors
