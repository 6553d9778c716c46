// Neighbour list build: per-particle support boxes, reverse search from wide particles, CSR.
#include "sphflood/neighbors/neighbor_list.hpp"

#include <algorithm>
#include <vector>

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
// Rows per chunk of the forward pass: enough chunks that two threads of unequal speed finish
// together, few enough that each chunk's claim and copy are a small part of its scan.
constexpr std::size_t kChunkRows = 1024;

// Rows up to this long are sorted by insertion (see sort_row).
constexpr std::ptrdiff_t kInsertionSortMax = 64;

// Sorts one neighbour row ascending (its entries are distinct). The forward entries arrive
// nearly sorted: the scan visits cell rows in ascending cell order and every cell's particles
// in ascending index, and the particles are numbered in cell order at every reordering, so
// only particles that changed cell since then, and the few reverse entries at the end, are
// out of place. Insertion sort costs one comparison per entry plus one move per inversion
// there, several times less than std::sort; long rows, whose disorder is not bounded, still
// go to std::sort. The result is the same either way: a sorted sequence of distinct values.
void sort_row(Index* first, Index* last) {
  if (last - first > kInsertionSortMax) {
    std::sort(first, last);
    return;
  }
  for (Index* i = first + 1; i < last; ++i) {
    const Index v = *i;
    Index* j = i;
    for (; j > first && *(j - 1) > v; --j) *j = *(j - 1);
    *j = v;
  }
}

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

  // Every m != k in the cells k's scan visits with accept(k, m), as original indices order[m],
  // written to `out` from position `used` on, sorted ascending; returns how many. `out` only
  // grows (never shrinks, so its elements are not zeroed again for every chunk). In a row of
  // the grid the cells [x0, x1] are consecutive in cell order, so each row is one contiguous
  // range. Branch-free: every candidate is written and the write position advances only when
  // the pair is accepted. About a third of the candidates of the scanned box are accepted, in
  // no predictable pattern, so a branch per candidate would be mispredicted often. The row is
  // sorted here, while it is still in the cache, rather than in a pass over the whole list.
  std::size_t append_forward(std::size_t k, std::span<const Index> order, std::vector<Index>& out,
                             std::size_t used) const {
    const Box b = scanned(k);
    const std::size_t first = used;
    for (int cy = b.y0; cy <= b.y1; ++cy) {
      const std::size_t row = static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_);
      const std::size_t lo = start_[row + static_cast<std::size_t>(b.x0)];
      const std::size_t hi = start_[row + static_cast<std::size_t>(b.x1) + 1];
      if (out.size() < used + (hi - lo)) out.resize(2 * (used + (hi - lo)));
      Index* __restrict dst = out.data() + used;
      std::size_t c = 0;
      for (std::size_t m = lo; m < hi; ++m) {
        dst[c] = order[m];
        c += static_cast<std::size_t>((m != k) & accept(k, m));
      }
      used += c;
    }
    sort_row(out.data() + first, out.data() + used);
    return used - first;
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
  // The box tests run in parallel into one flag per particle; the flags are then collected
  // in order (a byte scan, far cheaper than the tests).
  wide_.clear();
  if (criterion_ == NeighborCriterion::kSymmetric) {
    is_wide_.resize(n);
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
    for (std::size_t k = 0; k < n; ++k) is_wide_[k] = search.wide(k) ? 1 : 0;
    for (std::size_t k = 0; k < n; ++k)
      if (is_wide_[k]) wide_.push_back(static_cast<Index>(k));
  }
  const std::size_t wide_count = wide_.size();

  // Reverse counts first (few wide particles), so that every row's length is known as soon
  // as its own scan is done.
#pragma omp parallel for schedule(dynamic, 16) if (n >= kMinParallel)
  for (std::size_t w = 0; w < wide_count; ++w) {
    search.for_each_reverse(wide_[w], [&](std::size_t m) {
      Index& slot = reverse_count_[order[m]];
#pragma omp atomic
      ++slot;
    });
  }

  // Forward scans, one pass: rows in chunks of kChunkRows in particle order, each scanned into
  // a buffer of its own by whichever thread is free; then every chunk's place in the CSR follows
  // from the totals of those before it, and the chunks are copied there side by side. One pass
  // instead of a counting and a filling pass halves the distance tests; the result does not
  // depend on the thread count because every chunk lands at the same place whoever scanned it.
  position_.resize(n);
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
  for (std::size_t k = 0; k < n; ++k) position_[order[k]] = static_cast<Index>(k);
  const std::size_t chunks = (n + kChunkRows - 1) / kChunkRows;
  if (chunk_entries_.size() < chunks) chunk_entries_.resize(chunks);  // grow only: buffers are kept
  chunk_start_.resize(chunks + 1);
#pragma omp parallel for schedule(dynamic, 1) if (n >= kMinParallel)
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::size_t i0 = c * kChunkRows, i1 = std::min(n, i0 + kChunkRows);
    std::size_t used = 0, rows = 0;
    for (std::size_t i = i0; i < i1; ++i) {
      forward_count_[i] = static_cast<Index>(search.append_forward(position_[i], order, chunk_entries_[c], used));
      used += forward_count_[i];
      rows += std::size_t{forward_count_[i]} + reverse_count_[i];
    }
    chunk_start_[c + 1] = rows;
  }
  chunk_start_[0] = 0;
  for (std::size_t c = 0; c < chunks; ++c) chunk_start_[c + 1] += chunk_start_[c];
  const std::size_t total = chunk_start_[chunks];
  // Grow with some headroom so that a slowly rising pair count does not reallocate every
  // step; the storage never shrinks (entry_count() is offsets().back()).
  if (total > indices_.size()) indices_.resize(total + total / 8);
  std::size_t widest = 0;
#pragma omp parallel for schedule(dynamic, 1) reduction(max : widest) if (n >= kMinParallel)
  for (std::size_t c = 0; c < chunks; ++c) {
    const std::size_t i0 = c * kChunkRows, i1 = std::min(n, i0 + kChunkRows);
    std::size_t running = chunk_start_[c];
    const Index* from = chunk_entries_[c].data();
    for (std::size_t i = i0; i < i1; ++i) {
      offsets_[i] = running;
      std::copy(from, from + forward_count_[i], indices_.begin() + static_cast<std::ptrdiff_t>(running));
      from += forward_count_[i];
      const std::size_t count = std::size_t{forward_count_[i]} + reverse_count_[i];
      widest = std::max(widest, count);
      running += count;
    }
  }
  offsets_[n] = total;
  max_neighbors_ = widest;

  // Reverse entries take the slots after each row's forward entries, in whatever order the
  // threads reach them (counting the per-particle counter back down to zero), which the sort
  // below makes irrelevant.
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
  // gives the solver monotone memory access over j. The forward entries are sorted already;
  // only the rows with reverse entries (of the few wide particles) are sorted again. The
  // reverse entries were found from the wide particles' side, so wide_ lists the rows that
  // may have some only indirectly; the test on the row's length finds them exactly.
#pragma omp parallel for schedule(static) if (n >= kMinParallel)
  for (std::size_t i = 0; i < n; ++i)
    if (offsets_[i + 1] - offsets_[i] > forward_count_[i])
      sort_row(indices_.data() + offsets_[i], indices_.data() + offsets_[i + 1]);
}

}  // namespace sphflood::neighbors
