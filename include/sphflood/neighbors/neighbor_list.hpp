// CSR neighbour lists from a CellGrid with per-particle smoothing length (support 2h).
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sphflood/neighbors/cell_grid.hpp"

namespace sphflood::neighbors {

// Which pairs (i, j), j != i, enter the list of particle i.
enum class NeighborCriterion {
  // r_ij < 2 max(h_i, h_j): either support reaches. The pair set of the momentum equation,
  // whose fluid sum has an h_i half and an h_j half [formulation §2.2]. Symmetric: j is a
  // neighbour of i exactly when i is a neighbour of j.
  kSymmetric,
  // r_ij < 2 h_i: i's own support. The gather sums: density and alpha [formulation §1.2,
  // §1.4], corrected gradients [§2.4].
  kGather,
};

// "symmetric" or "gather"; throws InputError for any other name.
NeighborCriterion neighbor_criterion_from_name(const std::string& name);
std::string to_string(NeighborCriterion criterion);

// Radius that r_ij must stay strictly below: 2 max(h_i, h_j) or 2 h_i.
inline double pair_radius(NeighborCriterion criterion, double h_i, double h_j) {
  return criterion == NeighborCriterion::kSymmetric ? 2.0 * std::max(h_i, h_j) : 2.0 * h_i;
}

// Neighbour lists in compressed sparse row form: the neighbours of particle i (original
// index, as given to CellGrid::build) are indices()[offsets()[i] .. offsets()[i + 1]), sorted
// ascending. A pair is accepted when dx^2 + dy^2 < R^2 with dx = x_i - x_j, dy = y_i - y_j
// (dy = 0 in 1-D) and R = pair_radius(criterion, h_i, h_j), all in double precision.
//
// Search. The grid's cells have side s = 2 h_ref (CellGridOptions), so a particle does not
// search a fixed 3 x 3 block but the cells its own support box [x_i - 2h_i, x_i + 2h_i]^d
// touches; a particle with a large h scans a wide box and a small one a narrow box, and the
// cost follows the actual neighbour count (formulation §10 pitfall 7). In symmetric mode a
// small-h particle i must also find a large-h particle j whose support reaches it. Particle
// i therefore scans the bounding box of its support box and its adjacent cells (3 x 3 in
// 2-D). Any j with h_j <= h_ref that reaches i lies in those adjacent cells. The pairs still
// missing are those where j's support reaches beyond j's own adjacent cells. They are added by
// a second, reverse search from those few "wide" particles over the part of their support box
// outside their adjacent cells, keeping a pair only if i's scan did not already visit j's
// cell. So no pair is missed or counted twice, with no global h_max anywhere.
//
// Build. OpenMP: the reverse counts of the wide particles, then one forward pass over the
// particles in chunks, each scanned into a per-thread buffer and appended in chunk order, then
// the reverse entries, then each list is sorted ascending; the result is identical for any
// thread count. Storage is kept across rebuilds: when neither the particle count, the
// number of entries nor the number of wide particles grows past an earlier build, nothing is
// allocated (entry storage grows with 1/8 headroom for that reason). Lists are meant to be
// built once per time step and reused across the Newton-Raphson iterations of §1.4; pass
// h inflated by a safety factor to CellGrid::build if h may grow during those iterations.
class NeighborList {
 public:
  // Builds the lists from the positions and smoothing lengths stored in `grid` (its cell-order
  // copies), so the grid and the lists always describe the same particles.
  void build(const CellGrid& grid, NeighborCriterion criterion = NeighborCriterion::kSymmetric);

  NeighborCriterion criterion() const noexcept { return criterion_; }
  std::size_t particle_count() const noexcept { return offsets_.size() - 1; }
  // Total number of (i, j) entries; in symmetric mode each unordered pair appears twice.
  std::size_t entry_count() const noexcept { return offsets_.back(); }
  std::size_t max_neighbors() const noexcept { return max_neighbors_; }

  std::span<const Index> neighbors(std::size_t i) const noexcept {
    return std::span<const Index>(indices_).subspan(offsets_[i], offsets_[i + 1] - offsets_[i]);
  }
  std::span<const std::size_t> offsets() const noexcept { return offsets_; }  // size N + 1
  std::span<const Index> indices() const noexcept {
    return std::span<const Index>(indices_).first(entry_count());
  }

 private:
  template <int Dim>
  void build_impl(const CellGrid& grid);

  NeighborCriterion criterion_ = NeighborCriterion::kSymmetric;
  std::size_t max_neighbors_ = 0;
  std::vector<std::size_t> offsets_{0};
  std::vector<Index> indices_;
  std::vector<Index> forward_count_;  // per particle: entries found by its own scan
  std::vector<Index> reverse_count_;  // per particle: entries added by the reverse search
  std::vector<Index> wide_;           // cell-order positions of the wide particles
  std::vector<std::uint8_t> is_wide_;  // per cell-order position: 1 if wide (build scratch)
  std::vector<Index> position_;       // per particle: its cell-order position
  std::vector<std::vector<Index>> chunk_entries_;  // forward entries of each chunk of rows (scratch)
  std::vector<std::size_t> chunk_start_;           // per chunk: its first entry in the CSR
};

}  // namespace sphflood::neighbors
