// Bed particles on the DEM lattice and their sampling: MLS (default) or formulation §3's SPH sums.
#include "sphflood/terrain/bed.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>
#include <vector>

#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::terrain {

using Kernel = kernels::CubicSpline2D;

namespace {

// A fit is accepted only when its normal matrix is well conditioned (too few or collinear
// particles make it singular).
constexpr double kMinRcond = 1e-9;
// Below this bound on the reciprocal condition number the Cholesky solution is refined.
constexpr double kRefineBelow = 1e-4;

// ||A||_1, the largest absolute column sum of the symmetric matrix A.
template <int N>
double l1_norm(const Eigen::Matrix<double, N, N>& a) {
  return a.cwiseAbs().colwise().sum().maxCoeff();
}

// Upper bounds on ||L^-1||_inf and ||L^-1||_1 of a lower triangular L with a positive
// diagonal, from its comparison matrix M(L) (l_ii on the diagonal, -|l_ij| below it):
// |L^-1| <= M(L)^-1 entrywise and M(L)^-1 >= 0 [Higham 2002, Thm 8.12], so the row sums
// M(L)^-1 e and the column sums M(L)^-T e bound those of |L^-1|. Two triangular solves with a
// vector instead of forming L^-1 (a solve with a matrix, which Eigen does in its blocked
// general-size path).
template <int N>
std::pair<double, double> inverse_triangle_norms(const Eigen::Matrix<double, N, N>& l) {
  using Matrix = Eigen::Matrix<double, N, N>;
  using Vector = Eigen::Matrix<double, N, 1>;
  Matrix m = -l.cwiseAbs();
  m.diagonal() = l.diagonal();
  const Vector rows = m.template triangularView<Eigen::Lower>().solve(Vector::Ones());
  const Vector cols = m.template triangularView<Eigen::Lower>().transpose().solve(Vector::Ones());
  return {rows.maxCoeff(), cols.maxCoeff()};
}

// The fit's coefficients from its normal equations A c = b, or nothing where A is too badly
// conditioned: Eigen's reciprocal condition estimate (LDLT) at most kMinRcond. Every fluid
// particle solves one such system per step, and Eigen's pivoting LDLT with its estimate costs
// several times the Cholesky factorisation of the fixed-size matrix, which a positive definite
// A needs no pivoting for. So the Cholesky factor L decides first: from A = L L^T,
// ||A^{-1}||_1 <= ||L^{-T}||_1 ||L^{-1}||_1 = ||L^{-1}||_inf ||L^{-1}||_1, and the estimate,
// 1 / (||A||_1 est) with est <= ||A^{-1}||_1, is at least 1 / (||A||_1 ||L^{-1}||_inf
// ||L^{-1}||_1), and at least that with the bounds of inverse_triangle_norms. Where that is
// above twice the threshold (a factor far beyond the round-off of either), the estimate would
// have accepted too and the Cholesky solution is taken; only the doubtful rest runs Eigen's
// LDLT and its estimate. Which fit is taken is therefore the estimate's decision in every case.
template <int N>
double condition_bound(const Eigen::Matrix<double, N, N>& a, const Eigen::LLT<Eigen::Matrix<double, N, N>>& llt) {
  const double a_l1 = l1_norm(a);
  if (llt.info() != Eigen::Success || !(a_l1 > 0.0)) return 0.0;
  const auto [inv_l_inf, inv_l_1] = inverse_triangle_norms<N>(llt.matrixLLT());
  return 1.0 / (a_l1 * inv_l_inf * inv_l_1);
}

template <int N>
std::optional<Eigen::Matrix<double, N, 1>> solve_fit(const Eigen::Matrix<double, N, N>& a,
                                                     const Eigen::Matrix<double, N, 1>& b) {
  using Matrix = Eigen::Matrix<double, N, N>;
  const Eigen::LLT<Matrix> llt(a);
  const double bound = condition_bound<N>(a, llt);
  if (bound > 2.0 * kMinRcond) {
    // One step of iterative refinement brings the solution of a poorly conditioned fit (a
    // one-sided support at a raster edge or a nodata hole) back to the accuracy of the
    // pivoted LDLT; it costs one product and two triangular solves. Where the bound shows
    // cond_1(A) < 1e4, the solution is within 1e4 eps of it without, already round-off.
    Eigen::Matrix<double, N, 1> c = llt.solve(b);
    if (bound < kRefineBelow) c += llt.solve(b - a * c);
    return c;
  }
  const Eigen::LDLT<Matrix> ldlt(a);
  if (ldlt.info() == Eigen::Success && ldlt.rcond() > kMinRcond) return ldlt.solve(b);
  return std::nullopt;
}

using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

// The quadratic fit's system A c = b on a full support, whose reciprocal condition number is
// known to be at least 100 kRefineBelow (BedSampler::BedSampler), by its 3 x 3 blocks
// A = [P Q; Q^T R]: with the Schur complement S = R - Q^T P^-1 Q, the quadratic coefficients
// solve S c2 = b2 - Q^T P^-1 b1 and the others are c1 = P^-1 (b1 - Q c2). P (the moments up to
// order 2) and S (cond S <= cond A) are well conditioned there, so Eigen's closed-form 3 x 3
// inverses lose no more than the Cholesky factorisation would (measured on rough terrain: one
// ulp in elevation, 1.8e-15 in slope; BedSampler.FullSupportShortcutAgreesToRoundOff), at a
// fraction of the cost: the 6 x 6 factorisation and its triangular solves run Eigen's
// general-size loops with a division and a square root on the critical path of every column.
Vec6 solve_by_blocks(const Mat6& a, const Vec6& b) {
  const Eigen::Matrix3d p_inv = a.topLeftCorner<3, 3>().inverse();
  const Eigen::Matrix3d q = a.topRightCorner<3, 3>();
  const Eigen::Matrix3d p_inv_q = p_inv * q;
  const Eigen::Matrix3d s = a.bottomRightCorner<3, 3>() - q.transpose() * p_inv_q;
  const Eigen::Vector3d y = p_inv * b.head<3>();
  const Eigen::Vector3d c2 = s.inverse() * (b.tail<3>() - q.transpose() * y);
  Vec6 c;
  c << y - p_inv_q * c2, c2;
  return c;
}

// A bed particle within reach of the sample point: offset x_b - p, weight V_b W, elevation, n.
struct Neighbour {
  double rx, ry, w, b, n;
};

// Normal equations of the quadratic fit in offsets from the centroid, scaled by 1 / h_b.
// With phi = (1, qx, qy, qx^2 / 2, qx qy, qy^2 / 2) the 21 distinct entries of
// A = sum w phi phi^T are made of only the 15 moments m_ab = sum w qx^a qy^b (a + b <= 4), and
// b = sum w (b_b - b_ref) phi of 6 more: summing those (14 products and 21 sums per bed
// particle) instead of the 27 multiply-adds of the entries themselves. The halves and quarters
// are powers of two and so exact. Always inlined, so that the 21 sums stay in registers
// (docs/decisions.md has the measurement).
[[gnu::always_inline]] inline void normal_equations(const Neighbour* kept, std::size_t count,
                                                    const Vec2& centroid, double inv_h, double b_ref,
                                                    Mat6& A, Vec6& rhs) {
  double m00 = 0, m10 = 0, m01 = 0, m20 = 0, m11 = 0, m02 = 0, m30 = 0, m21 = 0, m12 = 0, m03 = 0;
  double m40 = 0, m31 = 0, m22 = 0, m13 = 0, m04 = 0;
  double r00 = 0, r10 = 0, r01 = 0, r20 = 0, r11 = 0, r02 = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const Neighbour& e = kept[k];
    const double x = (e.rx - centroid.x()) * inv_h, y = (e.ry - centroid.y()) * inv_h;
    const double w = e.w, wx = w * x, wy = w * y;
    const double wxx = wx * x, wxy = wx * y, wyy = wy * y;
    const double wxxx = wxx * x, wxxy = wxx * y, wxyy = wxy * y, wyyy = wyy * y;
    m00 += w, m10 += wx, m01 += wy, m20 += wxx, m11 += wxy, m02 += wyy;
    m30 += wxxx, m21 += wxxy, m12 += wxyy, m03 += wyyy;
    m40 += wxxx * x, m31 += wxxx * y, m22 += wxxy * y, m13 += wxyy * y, m04 += wyyy * y;
    const double wb = w * (e.b - b_ref), wbx = wb * x, wby = wb * y;
    r00 += wb, r10 += wbx, r01 += wby, r20 += wbx * x, r11 += wbx * y, r02 += wby * y;
  }
  A << m00, 0, 0, 0, 0, 0,
       m10, m20, 0, 0, 0, 0,
       m01, m11, m02, 0, 0, 0,
       0.5 * m20, 0.5 * m30, 0.5 * m21, 0.25 * m40, 0, 0,
       m11, m21, m12, 0.5 * m31, m22, 0,
       0.5 * m02, 0.5 * m12, 0.5 * m03, 0.25 * m22, 0.5 * m13, 0.25 * m04;
  A = A.selfadjointView<Eigen::Lower>();
  rhs << r00, r10, r01, 0.5 * r20, r11, 0.5 * r02;
}

// The condition bound of the quadratic fit on a full support: every lattice position within
// reach of the point at `offset` (in steps of the lattice, from a lattice position), all of
// them valid. It depends on the lattice geometry and kappa_b only.
double full_support_bound(const BedParticles& bed, const Vec2& offset) {
  const double h = bed.smoothing_length(), radius = Kernel::kSupport * h;
  const double beyond2 = radius * radius * (1.0 + 1e-12);
  const Kernel::AtH kernel(h);
  const double sx = bed.position(1, 0).x() - bed.position(0, 0).x();
  const double sy = bed.position(0, 1).y() - bed.position(0, 0).y();
  const int reach_x = static_cast<int>(std::ceil(radius / std::abs(sx))) + 1;
  const int reach_y = static_cast<int>(std::ceil(radius / std::abs(sy))) + 1;
  std::vector<Neighbour> kept;
  double shepard = 0.0, cx = 0.0, cy = 0.0;
  for (int row = -reach_y; row <= reach_y; ++row)
    for (int col = -reach_x; col <= reach_x; ++col) {
      const double rx = (col - offset.x()) * sx, ry = (row - offset.y()) * sy, r2 = rx * rx + ry * ry;
      const double w = bed.area() * kernel.value(std::sqrt(r2));
      if (!(r2 < beyond2 && w > 0.0)) continue;
      kept.push_back({rx, ry, w, 0.0, 0.0});
      shepard += w, cx += w * rx, cy += w * ry;
    }
  if (kept.size() < 6) return 0.0;
  Mat6 A;
  Vec6 rhs;
  normal_equations(kept.data(), kept.size(), Vec2(cx / shepard, cy / shepard), kernel.inv_h, 0.0, A, rhs);
  return condition_bound<6>(A, Eigen::LLT<Mat6>(A));
}

// The bed particles within reach of p: valid, within the support and of positive weight, in
// lattice order; `reached` counts those within the support, valid or not.
struct MlsSupport {
  const Neighbour* kept = nullptr;
  std::size_t count = 0, reached = 0;
  bool clipped = false;  // the support box was cut by the raster's edge
};

MlsSupport mls_support(const BedParticles& bed, const Vec2& p) {
  const double h = bed.smoothing_length();
  const double radius = Kernel::kSupport * h;
  int col0, col1, row0, row1;
  MlsSupport out;
  out.clipped = bed.cell_range(p, radius, col0, col1, row0, row1);
  const double beyond2 = radius * radius * (1.0 + 1e-12);
  const Kernel::AtH kernel(h);  // 1 / h and the normalisation once per sample
  // The weights of the bed particles in the box around p. x_b - p splits into a column and a row
  // offset (the lattice position's coordinates are first + col dx and first + row dy), formed
  // once per column and per row. The box is scanned branch-free: every candidate is written,
  // and the write position advances only for one that is valid, within the support and of
  // positive weight (which candidates of the box lie beyond the support follows p in no pattern
  // that the branch predictor learns). The slack of beyond2 makes sure that W would be 0 there
  // up to round-off (|r| / h >= 2 (1 - 1e-12)); the root and the kernel of those are computed
  // and discarded. The kept ones stay in lattice order, so every sum of the fit adds the same
  // terms in the same order as a scan that skips the others. Scratch grows to the largest box.
  static thread_local std::vector<Neighbour> near;
  static thread_local std::vector<double> column_rx, box_r2, box_w;
  if (col0 > col1 || row0 > row1) return out;
  const std::size_t box_cols = static_cast<std::size_t>(col1 - col0 + 1);
  const std::size_t box = box_cols * static_cast<std::size_t>(row1 - row0 + 1);
  if (near.size() < box) {
    near.resize(box);
    box_r2.resize(box);
    box_w.resize(box);
  }
  if (column_rx.size() < box_cols) column_rx.resize(box_cols);
  Neighbour* __restrict kept = near.data();
  double* __restrict rx_of = column_rx.data();
  double* __restrict r2_of = box_r2.data();
  double* __restrict w_of = box_w.data();
  for (int col = col0; col <= col1; ++col) rx_of[col - col0] = bed.position(col, 0).x() - p.x();
  std::size_t k = 0;
  for (int row = row0; row <= row1; ++row) {
    const double ry = bed.position(0, row).y() - p.y(), ry2 = ry * ry;
    for (std::size_t c = 0; c < box_cols; ++c, ++k) r2_of[k] = rx_of[c] * rx_of[c] + ry2;
  }
  // The weights of the whole box in one loop without a branch, which GCC vectorises (this file
  // is compiled with -fno-math-errno, so std::sqrt needs no error path; the same results): the
  // scalar kernel's selection between its two pieces compiled to branches on q < 1 and q < 2,
  // mispredicted for a good share of the box.
  const double area = bed.area();
  for (k = 0; k < box; ++k) w_of[k] = area * kernel.value(std::sqrt(r2_of[k]));
  std::size_t count = 0, reached = 0;
  k = 0;
  for (int row = row0; row <= row1; ++row) {
    const double ry = bed.position(0, row).y() - p.y();
    const std::size_t at = bed.index(col0, row);
    const std::uint8_t* __restrict valid = bed.valid_data() + at;
    const double* __restrict elevation = bed.elevation_data() + at;
    const double* __restrict manning = bed.manning_data() + at;
    for (std::size_t c = 0; c < box_cols; ++c, ++k) {
      const double w = w_of[k];
      kept[count] = {rx_of[c], ry, w, elevation[c], manning[c]};
      const bool reach = (r2_of[k] < beyond2) & (w > 0.0);
      count += static_cast<std::size_t>((valid[c] != 0) & reach);
      reached += static_cast<std::size_t>(reach);
    }
  }
  out.kept = kept;
  out.count = count;
  out.reached = reached;
  return out;
}

// The fit at p from its support (kept[0, count), offsets from p): the Shepard sums and
// Manning's n, then the quadratic, the linear or the constant fit, each only where well
// conditioned; `full` takes the quadratic by blocks without the condition bound.
BedSample mls_fit(const Neighbour* kept, std::size_t count, bool full, double h) {
  BedSample s;
  s.neighbours = static_cast<int>(count);
  const double b_ref = kept[0].b;
  double shepard = 0.0, weighted_n = 0.0, weighted_b = 0.0, centroid_x = 0.0, centroid_y = 0.0;
  for (std::size_t k = 0; k < count; ++k) {
    const Neighbour& e = kept[k];
    shepard += e.w;
    weighted_n += e.w * e.n;
    weighted_b += e.w * (e.b - b_ref);
    centroid_x += e.w * e.rx;
    centroid_y += e.w * e.ry;
  }
  s.shepard_sum = shepard;
  s.manning = weighted_n / shepard;
  const Vec2 centroid(centroid_x / shepard, centroid_y / shepard);

  // The normal equations in offsets from the centroid, scaled by h_b. Centring
  // keeps the system well conditioned beside holes and edges, where p is far from the middle
  // of its bed particles.
  const double inv_h = 1.0 / h;
  Mat6 A;
  Vec6 rhs;
  normal_equations(kept, count, centroid, inv_h, b_ref, A, rhs);
  const Vec2 q0 = -centroid * inv_h;  // p in the fit's coordinates

  // Try the quadratic, then the linear, then the constant fit, each only where well conditioned.
  if (s.neighbours >= 6) {
    if (const auto solution = full ? std::optional<Vec6>(solve_by_blocks(A, rhs)) : solve_fit<6>(A, rhs)) {
      const Vec6& c = *solution;
      Mat2 H;
      H << c[3], c[4], c[4], c[5];
      const Vec2 g(c[1], c[2]);
      s.elevation = b_ref + c[0] + g.dot(q0) + 0.5 * q0.dot(H * q0);
      s.gradient = (g + H * q0) / h;
      s.curvature = H / (h * h);
      s.order = 2;
      return s;
    }
  }
  if (s.neighbours >= 3) {
    if (const auto solution = solve_fit<3>(A.topLeftCorner<3, 3>(), rhs.head<3>())) {
      const Eigen::Vector3d& c = *solution;
      const Vec2 g(c[1], c[2]);
      s.elevation = b_ref + c[0] + g.dot(q0);
      s.gradient = g / h;
      s.order = 1;
      return s;
    }
  }
  s.elevation = b_ref + weighted_b / s.shepard_sum;
  s.order = 0;
  return s;
}

}  // namespace

BedParticles::BedParticles(const Dem& dem, const Roughness& roughness, double kappa_b)
    : width_(dem.width()), height_(dem.height()), kappa_(kappa_b) {
  if (!(kappa_b > 0.0)) throw InputError("bed.kappa must be positive (got " +
                                         std::to_string(kappa_b) + ")");
  if (!roughness.per_cell.empty() && roughness.per_cell.size() != dem.cell_count())
    throw InputError("roughness grid does not match the DEM grid");
  first_ = dem.geo.cell_centre_local(0, 0);
  step_x_ = dem.geo.geotransform[1];
  step_y_ = dem.geo.geotransform[5];
  area_ = dem.cell_area();
  h_ = kappa_b * spacing();
  b_ = dem.elevation;
  valid_ = dem.valid;
  n_.resize(b_.size());
  for (std::size_t k = 0; k < b_.size(); ++k) {
    n_[k] = roughness.at(k);
    if (!valid_[k]) b_[k] = 0.0;
  }
  count_ = dem.valid_count();
}

bool BedParticles::cell_range(const Vec2& p, double radius, int& col0, int& col1, int& row0,
                              int& row1) const {
  const double ca = (p.x() - radius - first_.x()) / step_x_;
  const double cb = (p.x() + radius - first_.x()) / step_x_;
  const double ra = (p.y() - radius - first_.y()) / step_y_;
  const double rb = (p.y() + radius - first_.y()) / step_y_;
  const auto clamp_floor = [](double v, int n) {
    return static_cast<int>(std::clamp(std::floor(v), -1.0, static_cast<double>(n)));
  };
  const auto clamp_ceil = [](double v, int n) {
    return static_cast<int>(std::clamp(std::ceil(v), -1.0, static_cast<double>(n)));
  };
  const int c0 = clamp_ceil(std::min(ca, cb), width_), c1 = clamp_floor(std::max(ca, cb), width_);
  const int r0 = clamp_ceil(std::min(ra, rb), height_), r1 = clamp_floor(std::max(ra, rb), height_);
  col0 = std::max(0, c0);
  col1 = std::min(width_ - 1, c1);
  row0 = std::max(0, r0);
  row1 = std::min(height_ - 1, r1);
  return c0 < 0 || c1 > width_ - 1 || r0 < 0 || r1 > height_ - 1;
}

BedOperator bed_operator_from_name(const std::string& name) {
  if (name == "mls") return BedOperator::kMls;
  if (name == "sph") return BedOperator::kSph;
  throw InputError("unknown bed operator '" + name + "': use \"mls\" or \"sph\"");
}

std::string to_string(BedOperator op) { return op == BedOperator::kMls ? "mls" : "sph"; }

// The full-support shortcut: a sample whose support is full solves its quadratic fit by
// blocks (solve_by_blocks) without the condition bound, where the bound of a full support is
// known to be far above kRefineBelow (solve_fit would take the Cholesky solution unrefined
// there, which the blocks' solution equals to round-off). The bound of
// a full support depends only on the lattice (steps, kappa_b) and on where the point sits in
// its cell; it is evaluated here at 9 x 9 positions over a cell and must be at least
// 100 kRefineBelow at every one (measured with kappa_b = 1.2 on square cells: 0.0229 to 0.0254,
// smooth in the position; at the edges of the reservoir sample and beside its nodata blocks,
// 0.0012 and up). Otherwise (a small kappa_b, very elongated cells) every sample computes it.
BedSampler::BedSampler(const BedParticles& bed, BedOperator op, double eta_factor)
    : bed_(bed), op_(op), eta2_(std::pow(eta_factor * bed.smoothing_length(), 2)) {
  if (op_ != BedOperator::kMls) return;
  double worst = std::numeric_limits<double>::infinity();
  for (int a = 0; a <= 8; ++a)
    for (int c = 0; c <= 8; ++c) worst = std::min(worst, full_support_bound(bed_, Vec2(a / 8.0, c / 8.0)));
  full_support_good_ = worst >= 100.0 * kRefineBelow;
}

BedSample BedSampler::sample(const Vec2& p) const {
  return op_ == BedOperator::kMls ? sample_mls(p) : sample_sph(p);
}

// Moving least squares: minimise sum_b w_b (b_b - [c0 + g.r + r.H.r / 2])^2 with
// w_b = V_b W(|r_b|, h_b), r_b = x_b - p. Offsets are scaled by h_b to keep the normal
// matrix well conditioned, and elevations are taken relative to the first neighbour's so that
// large absolute heights (3000 m) do not cost digits.
BedSample BedSampler::sample_mls(const Vec2& p) const {
  const MlsSupport support = mls_support(bed_, p);
  if (support.count == 0) return BedSample{};
  const bool full = full_support_good_ && !support.clipped && support.count == support.reached;
  return mls_fit(support.kept, support.count, full, bed_.smoothing_length());
}

// Formulation §3 as written for SWE-SPHysics (bottom_2D.f, celij_b_2D.f, celij_b_c_2D.f).
BedSample BedSampler::sample_sph(const Vec2& p) const {
  const double h = bed_.smoothing_length();
  const double radius = Kernel::kSupport * h;
  int col0, col1, row0, row1;
  bed_.cell_range(p, radius, col0, col1, row0, row1);

  BedSample s;
  double sum_b = 0.0, sum_n = 0.0;
  Mat2 M = Mat2::Zero();
  for (int row = row0; row <= row1; ++row)
    for (int col = col0; col <= col1; ++col) {
      if (!bed_.valid(col, row)) continue;
      const Vec2 x_ib = p - bed_.position(col, row);
      const double r = x_ib.norm();
      const double w = bed_.area() * Kernel::value(r, h);
      if (w <= 0.0) continue;
      s.shepard_sum += w;
      sum_b += w * bed_.elevation(col, row);
      sum_n += w * bed_.manning(col, row);
      ++s.neighbours;
      if (r > 0.0) {
        const Vec2 grad_w = Kernel::derivative(r, h) * x_ib / r;
        M -= bed_.area() * grad_w * x_ib.transpose();
      }
    }
  if (s.neighbours == 0) return s;
  s.elevation = sum_b / s.shepard_sum;
  s.manning = sum_n / s.shepard_sum;
  s.order = 0;
  const Mat2 L = std::abs(M.determinant()) > 1e-6 ? Mat2(M.inverse()) : Mat2(Mat2::Identity());

  for (int row = row0; row <= row1; ++row)
    for (int col = col0; col <= col1; ++col) {
      if (!bed_.valid(col, row)) continue;
      const Vec2 x_ib = p - bed_.position(col, row);
      const double r = x_ib.norm();
      if (r <= 0.0 || r >= radius) continue;
      const Vec2 grad_w = L * (Kernel::derivative(r, h) * x_ib / r);
      const double db = bed_.elevation(col, row) - s.elevation;
      s.gradient += bed_.area() * db * grad_w;
      const double r2 = r * r + eta2_;
      const double F = -grad_w.dot(x_ib) / r2;
      s.curvature += bed_.area() * db * F * (4.0 * x_ib * x_ib.transpose() / r2 - Mat2::Identity());
    }
  return s;
}

}  // namespace sphflood::terrain
