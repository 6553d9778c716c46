// The pair-interaction layer, its pairs: the support filters and the geometry of a row's pairs
// (x_ij, r, grad W for either smoothing length), for the fluid candidates and the row's wall
// ghosts alike. The rows and threads: swe/pair_loop.hpp.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/neighbors/cell_grid.hpp"
#include "sphflood/swe/pair_loop.hpp"

namespace sphflood::swe {

// Per-thread scratch of a pair pass: the kept candidates of one row and `Columns` arrays of
// doubles, each with room for every candidate of the row (segments of one buffer).
template <int Columns>
class PairScratch {
 public:
  // Room for `candidates` entries per column; the columns are then column(0) ... column(Columns - 1).
  void fit(std::size_t candidates) {
    stride_ = candidates;
    if (index_.size() < candidates) index_.resize(candidates);
    if (values_.size() < Columns * candidates) values_.resize(Columns * candidates);
  }
  neighbors::Index* index() { return index_.data(); }
  double* column(int k) { return values_.data() + static_cast<std::size_t>(k) * stride_; }

 private:
  std::vector<neighbors::Index> index_;
  std::vector<double> values_;
  std::size_t stride_ = 0;
};

// One row's pairs as a filter keeps them, in candidate order, c < count: the partner j (a row,
// or in the wall segment a ghost), the offset x_i - x_j, r^2, r and h_j, and the kernel-gradient
// factors dw = W'(r, h) / r for h_i and h_j (grad W = dw x_ij; 0 beyond that length's support).
// A filter leaves null what it does not form.
struct RowPairs {
  std::size_t count = 0;
  const neighbors::Index* j = nullptr;
  const double* dx = nullptr;
  const double* dy = nullptr;
  const double* r2 = nullptr;
  const double* r = nullptr;
  const double* hj = nullptr;
  const double* dwi = nullptr;
  const double* dwj = nullptr;
};

// Per-thread scratch of the wall segment (a row has few ghosts).
struct WallScratch {
  std::vector<neighbors::Index> k;
  std::vector<double> dx, dy, r2, r, dw;
};

// The support filters and pair geometry. Each filter keeps the candidates branch-free (about
// 40 % of the candidates lie beyond the support, in no predictable pattern), so the pass's
// pair loop has no branch on the distance, and forms the kernel terms in a loop of their own
// that GCC vectorises (as scalar code the kernel's choice between its two pieces compiled to
// mispredicted branches). Files that include this compile with -fno-math-errno (CMakeLists),
// so that the square roots need no error path.
template <int Dim>
class PairGeometry {
 public:
  using K = kernels::CubicSpline<Dim>;
  static constexpr int kOwnColumns = 4;     // dx, dy, r2, w
  static constexpr int kEitherColumns = 9;  // dx, dy, r2, hj, 1/h_j, sigma/h_j^(d+1), r, dwi, dwj
  static constexpr int kDistanceColumns = 4;  // r, m and two for the pass

  explicit PairGeometry(const PairInputs& in) : in_(in) {}

  // Every candidate of row i and then every wall ghost (no support filter: the density's h
  // changes during its iterations, and the kernel is 0 beyond 2h): the distances in
  // s.column(0) and the masses in s.column(1); returns their number.
  std::size_t candidate_distances(std::size_t i, const double* mass, const double* ghost_mass,
                                  PairScratch<kDistanceColumns>& s) const {
    const std::size_t begin = in_.offsets[i], nb = in_.offsets[i + 1] - begin;
    const std::size_t k0 = in_.ghost_offsets[i], nv = in_.ghost_offsets[i + 1] - k0;
    s.fit(nb + nv);
    double* __restrict rr = s.column(0);
    double* __restrict mm = s.column(1);
    const double* __restrict x = in_.x;
    const double* __restrict y = in_.y;
    std::size_t count = 0;
    // r^2 gathered first, the roots in a loop of their own that GCC vectorises.
    for (std::size_t o = begin; o < begin + nb; ++o, ++count) {
      const std::size_t j = in_.pairs[o];
      const double dx = x[i] - x[j];
      rr[count] = Dim == 1 ? std::abs(dx) : dx * dx + (y[i] - y[j]) * (y[i] - y[j]);
      mm[count] = mass[j];
    }
    if constexpr (Dim == 2)
      for (std::size_t c = 0; c < count; ++c) rr[c] = std::sqrt(rr[c]);
    for (std::size_t k = k0; k < k0 + nv; ++k, ++count) {
      const double dx = x[i] - in_.ghost_x[k], dy = y[i] - in_.ghost_y[k];
      rr[count] = std::sqrt(dx * dx + dy * dy);
      mm[count] = ghost_mass[k];
    }
    return count;
  }

  // Row i's pairs within its own support (0 < r_ij < 2 h_i) with dwi = W'(r, h_i) / r, in `s`.
  RowPairs own_support(std::size_t i, PairScratch<kOwnColumns>& s) const {
    s.fit(in_.offsets[i + 1] - in_.offsets[i]);
    neighbors::Index* near = s.index();
    const std::size_t count = keep_within<false>(i, near, s);
    const double* __restrict r2_of = s.column(2);
    double* __restrict w_of = s.column(3);
    const double inv_h = in_.inv_h[i], dw_scale = in_.dw_scale[i];
    for (std::size_t c = 0; c < count; ++c) {
      const double r = std::sqrt(r2_of[c]);
      w_of[c] = dw_scale * K::shape_derivative(r * inv_h) / r;
    }
    return {count, near, s.column(0), s.column(1), r2_of, nullptr, nullptr, w_of, nullptr};
  }

  // Row i's pairs within either support (0 < r_ij < 2 max(h_i, h_j)), in `s`. With `keep`, the
  // pairs and their mean gradient factor go into keep's slots too.
  RowPairs either_support(std::size_t i, PairScratch<kEitherColumns>& s, SupportPairs* keep) const {
    const std::size_t begin = in_.offsets[i];
    s.fit(in_.offsets[i + 1] - begin);
    neighbors::Index* near = keep ? keep->index(begin) : s.index();
    const std::size_t count = keep_within<true>(i, near, s);
    const RowPairs p{count, near, s.column(0), s.column(1), s.column(2), s.column(6), s.column(3), s.column(7),
                     s.column(8)};
    kernel_gradients(i, count, near, s);
    if (keep) {
      keep->set_count(i, count);
      const double* __restrict dwi = p.dwi;
      const double* __restrict dwj = p.dwj;
      double* __restrict mean = keep->gradient(begin);
      for (std::size_t c = 0; c < count; ++c) mean[c] = 0.5 * (dwi[c] + dwj[c]);
    }
    return p;
  }

  // Row i's wall ghosts within its support (0 < r < 2 h_i), the last segment of its pairs,
  // with dw = dw_over_r(r) (the pass's form of W'(r, h_i) / r), in `s`.
  template <typename DwOverR>
  RowPairs wall_support(std::size_t i, WallScratch& s, DwOverR dw_over_r) const {
    const std::size_t k0 = in_.ghost_offsets[i], n = in_.ghost_offsets[i + 1] - k0;
    if (n == 0) return {};
    if (s.k.size() < n) {
      s.k.resize(n);
      for (auto* a : {&s.dx, &s.dy, &s.r2, &s.r, &s.dw}) a->resize(n);
    }
    const double support = 2.0 * in_.h[i];
    std::size_t count = 0;
    for (std::size_t k = k0; k < k0 + n; ++k) {
      const double dx = in_.x[i] - in_.ghost_x[k], dy = in_.y[i] - in_.ghost_y[k];
      const double r = std::sqrt(dx * dx + dy * dy);
      if (r >= support || r <= 0.0) continue;
      s.k[count] = static_cast<neighbors::Index>(k);
      s.dx[count] = dx;
      s.dy[count] = dy;
      s.r2[count] = r * r;
      s.r[count] = r;
      s.dw[count] = dw_over_r(r);
      ++count;
    }
    // A ghost carries h_i: one kernel factor serves both halves.
    return {count, s.k.data(), s.dx.data(), s.dy.data(), s.r2.data(), s.r.data(), nullptr, s.dw.data(), s.dw.data()};
  }

 private:
  // The candidates of row i within 2 h_i or, with Either, within 2 max(h_i, h_j), kept
  // branch-free (every candidate is written, the count advances only for a kept one): the
  // partners in `near`, the offsets x_i - x_j and r^2 in columns 0-2 and (Either) h_j in 3.
  template <bool Either, int Columns>
  std::size_t keep_within(std::size_t i, neighbors::Index* __restrict near, PairScratch<Columns>& s) const {
    double* __restrict dx_of = s.column(0);
    double* __restrict dy_of = s.column(1);
    double* __restrict r2_of = s.column(2);
    double* __restrict hj_of = s.column(3);
    const double* __restrict x = in_.x;
    const double* __restrict y = in_.y;
    const double* __restrict hh = in_.h;
    const double support_i2 = 4.0 * hh[i] * hh[i];
    std::size_t count = 0;
    for (std::size_t o = in_.offsets[i]; o < in_.offsets[i + 1]; ++o) {
      const std::size_t j = in_.pairs[o];
      const double dx = x[i] - x[j], dy = Dim == 2 ? y[i] - y[j] : 0.0;
      const double r2 = dx * dx + dy * dy;
      near[count] = static_cast<neighbors::Index>(j);
      dx_of[count] = dx;
      dy_of[count] = dy;
      r2_of[count] = r2;
      if constexpr (Either) {
        const double hj = hh[j];
        hj_of[count] = hj;
        count += static_cast<std::size_t>((r2 > 0.0) & ((r2 < support_i2) | (r2 < 4.0 * hj * hj)));
      } else {
        count += static_cast<std::size_t>((r2 < support_i2) & (r2 > 0.0));
      }
    }
    return count;
  }

  // grad W = dw x_ij, dw = W'(r, h) / r, for either smoothing length: both formed for every pair
  // and then selected (a conditional computation would need -fno-trapping-math to vectorise).
  // The columns of either_support: r2 and hj in, r, dwi and dwj out (4 and 5 are the
  // candidates' 1/h and sigma / h^(d+1)).
  void kernel_gradients(std::size_t i, std::size_t count, const neighbors::Index* __restrict near,
                        PairScratch<kEitherColumns>& s) const {
    double* __restrict inv_hj = s.column(4);
    double* __restrict dw_scale_j = s.column(5);
    for (std::size_t c = 0; c < count; ++c) {
      inv_hj[c] = in_.inv_h[near[c]];
      dw_scale_j[c] = in_.dw_scale[near[c]];
    }
    const double* __restrict r2_of = s.column(2);
    const double* __restrict hj_of = s.column(3);
    double* __restrict r_of = s.column(6);
    double* __restrict dwi_of = s.column(7);
    double* __restrict dwj_of = s.column(8);
    const double dw_scale_i = in_.dw_scale[i], inv_h_i = in_.inv_h[i];
    const double support_i2 = 4.0 * in_.h[i] * in_.h[i];
    // The arrays are disjoint segments of one buffer; GCC cannot see that and would need more
    // run-time alias checks than it allows.
#pragma GCC ivdep
    for (std::size_t c = 0; c < count; ++c) {
      const double r2 = r2_of[c], hj = hj_of[c], support_j2 = 4.0 * hj * hj;
      const double r = std::sqrt(r2), inv_r = 1.0 / r;
      r_of[c] = r;
      const double ti = dw_scale_i * K::shape_derivative(r * inv_h_i) * inv_r;
      const double tj = dw_scale_j[c] * K::shape_derivative(r * inv_hj[c]) * inv_r;
      dwi_of[c] = r2 < support_i2 ? ti : 0.0;
      dwj_of[c] = r2 < support_j2 ? tj : 0.0;
    }
  }

  PairInputs in_;
};

}  // namespace sphflood::swe
