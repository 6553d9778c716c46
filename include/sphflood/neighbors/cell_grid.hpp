// Uniform cell grid over a 1-D or 2-D particle set, built by counting sort in O(N).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace sphflood::neighbors {

// Particle and cell index type. 32 bits halve the memory traffic of the neighbour lists, which
// every SPH sum streams through; sets are limited to CellGrid::kMaxParticles particles.
using Index = std::uint32_t;

// How the cell size is chosen.
struct CellGridOptions {
  // The cell size is s = 2 h_ref (the support of the cubic spline, formulation §1.1) with
  // h_ref the `h_quantile` quantile of the smoothing lengths (0.5 = median). Sizing from a
  // typical h instead of max h avoids formulation §10 pitfall 7: one huge-h particle at a
  // wet/dry front would otherwise make every cell huge and the search nearly O(N^2).
  // Particles with h_i > h_ref simply search more cells.
  double h_quantile = 0.5;
  // Upper bound on the number of cells, as a multiple of the particle count (plus a constant
  // allowance). A sparse set (a thin river across a large box, a stray particle far away)
  // would otherwise need more cells than memory allows; the cell size is then enlarged until
  // the bound holds. Correctness never depends on the cell size, only the cost does.
  double max_cells_per_particle = 16.0;
};

// Particles binned into square cells of side s covering their bounding box. Cell (cx, cy) is
// [x0 + cx s, x0 + (cx+1) s) x [y0 + cy s, y0 + (cy+1) s); linear index c = cy * nx + cx
// (row-major, x fastest). In 1-D there is one row. Building is a stable counting sort:
// count per cell, exclusive prefix sum, scatter; particles within a cell keep ascending
// original index, so the order is deterministic. Storage is kept across rebuilds, so a
// rebuild with no more particles and cells than before does not allocate.
class CellGrid {
 public:
  static constexpr std::size_t kMaxParticles = std::size_t{1} << 26;

  // Bins the particles at (x_i, y_i) with smoothing lengths h_i (m). `dim` is 1 or 2; in 1-D
  // `y` may be empty and is ignored. Throws InputError for sizes that do not match,
  // non-finite coordinates, h_i <= 0 or non-finite, or an out-of-range option.
  void build(std::span<const double> x, std::span<const double> y, std::span<const double> h,
             int dim, const CellGridOptions& options = {});

  int dim() const noexcept { return dim_; }
  std::size_t particle_count() const noexcept { return order_.size(); }
  double reference_h() const noexcept { return h_ref_; }  // h_ref, m
  double cell_size() const noexcept { return cell_size_; }  // s = 2 h_ref unless enlarged, m
  double origin_x() const noexcept { return x0_; }  // lower corner of cell (0, 0), m
  double origin_y() const noexcept { return y0_; }
  int cells_x() const noexcept { return nx_; }
  int cells_y() const noexcept { return ny_; }
  std::size_t cell_count() const noexcept {
    return static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  }

  // Cell column of abscissa x, clamped to [0, nx - 1]. Monotone non-decreasing in x (a
  // subtraction and a multiplication by a positive constant, both correctly rounded), which
  // the neighbour search relies on to bound its cell ranges exactly.
  int cell_x(double x) const noexcept { return clamp_cell((x - x0_) * inv_cell_size_, nx_); }
  // Cell row of ordinate y, clamped to [0, ny - 1]; always 0 in 1-D.
  int cell_y(double y) const noexcept {
    return dim_ == 1 ? 0 : clamp_cell((y - y0_) * inv_cell_size_, ny_);
  }
  std::size_t cell_index(int cx, int cy) const noexcept {
    return static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_) +
           static_cast<std::size_t>(cx);
  }

  // Cell order: order()[k] is the original index of the k-th particle sorted by cell. A solver
  // can gather its arrays through it (x_new[k] = x[order[k]]) for memory locality.
  std::span<const Index> order() const noexcept { return order_; }
  // Size cell_count() + 1: the particles of cell c are order()[cell_start()[c] ..
  // cell_start()[c + 1]).
  std::span<const Index> cell_start() const noexcept { return cell_start_; }
  // Linear cell index of the k-th particle in cell order (non-decreasing in k).
  std::span<const Index> sorted_cell() const noexcept { return sorted_cell_; }
  // Copies of x, y, h in cell order, so that a search streams through contiguous memory even
  // when the caller's arrays are not sorted. sorted_y() is empty in 1-D.
  std::span<const double> sorted_x() const noexcept { return sorted_x_; }
  std::span<const double> sorted_y() const noexcept { return sorted_y_; }
  std::span<const double> sorted_h() const noexcept { return sorted_h_; }

 private:
  // The build's steps after the checks (cell_grid.cpp).
  void lay_out_cells(double xmin, double xmax, double ymin, double ymax, std::span<const double> h,
                     const CellGridOptions& options);
  void sort_by_cell(std::span<const double> x, std::span<const double> y);
  static int clamp_cell(double u, int n) noexcept {
    // Clamp before converting: u may lie far outside the grid (the search box of a particle
    // near the edge) and converting an out-of-range double to int is undefined. The first
    // test also sends NaN to cell 0. For u >= 0 truncation is floor.
    if (!(u >= 0.0)) return 0;
    if (u >= static_cast<double>(n)) return n - 1;
    return static_cast<int>(u);
  }

  int dim_ = 2;
  int nx_ = 1, ny_ = 1;  // an empty grid still has one (empty) cell
  double h_ref_ = 0.0, cell_size_ = 1.0, inv_cell_size_ = 1.0;
  double x0_ = 0.0, y0_ = 0.0;
  std::vector<Index> order_, cell_start_{0, 0}, sorted_cell_, cell_of_;
  std::vector<Index> cursor_;       // build scratch: a histogram, then cursors, per thread and cell
  std::vector<Index> range_total_;  // build scratch: particles per thread's range of cells, summed
  std::vector<double> sorted_x_, sorted_y_, sorted_h_, scratch_h_;
};

}  // namespace sphflood::neighbors
