// 1-D bed sampling by kernel-weighted quadratic least squares (the 1-D `mls` operator).
#include "sphflood/terrain/bed_line.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::terrain {

BedLine::BedLine(double x0, double dx, std::vector<double> elevation, std::vector<double> manning,
                 double kappa_b)
    : x0_(x0), dx_(dx), h_(kappa_b * dx), b_(std::move(elevation)), n_(std::move(manning)) {
  if (!(dx > 0.0)) throw InputError("1-D bed: spacing must be positive");
  if (b_.empty()) throw InputError("1-D bed: no bed particles");
  if (n_.size() != b_.size()) n_.assign(b_.size(), n_.empty() ? 0.0 : n_.front());
}

bool BedLine::flat() const {
  const auto [lo, hi] = std::minmax_element(b_.begin(), b_.end());
  return *lo == *hi;
}

BedSample BedLine::sample(double x) const {
  using K = kernels::CubicSpline1D;
  const double radius = K::kSupport * h_;
  const int n = static_cast<int>(b_.size());
  const int k0 = std::max(0, static_cast<int>(std::ceil((x - radius - x0_) / dx_)));
  const int k1 = std::min(n - 1, static_cast<int>(std::floor((x + radius - x0_) / dx_)));
  BedSample s;
  double sum_n = 0.0, centroid = 0.0;
  for (int k = k0; k <= k1; ++k) {
    const double r = x0_ + k * dx_ - x;
    const double w = dx_ * K::value(std::abs(r), h_);
    if (w <= 0.0) continue;
    s.shepard_sum += w;
    sum_n += w * n_[k];
    centroid += w * r;
    ++s.neighbours;
  }
  if (s.neighbours == 0) return s;
  s.manning = sum_n / s.shepard_sum;
  centroid /= s.shepard_sum;
  const double b_ref = b_[std::clamp(static_cast<int>(std::lround((x - x0_) / dx_)), k0, k1)];
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int k = k0; k <= k1; ++k) {
    const double r = x0_ + k * dx_ - x;
    const double w = dx_ * K::value(std::abs(r), h_);
    if (w <= 0.0) continue;
    const double q = (r - centroid) / h_;
    const Eigen::Vector3d phi(1.0, q, 0.5 * q * q);
    A += w * phi * phi.transpose();
    rhs += w * (b_[k] - b_ref) * phi;
  }
  const double q0 = -centroid / h_;
  constexpr double kMinRcond = 1e-9;
  if (s.neighbours >= 3) {
    Eigen::LDLT<Eigen::Matrix3d> ldlt(A);
    if (ldlt.info() == Eigen::Success && ldlt.rcond() > kMinRcond) {
      const Eigen::Vector3d c = ldlt.solve(rhs);
      s.elevation = b_ref + c[0] + c[1] * q0 + 0.5 * c[2] * q0 * q0;
      s.gradient = Vec2((c[1] + c[2] * q0) / h_, 0.0);
      s.curvature(0, 0) = c[2] / (h_ * h_);
      s.order = 2;
      return s;
    }
  }
  if (s.neighbours >= 2) {
    const Eigen::Matrix2d A2 = A.topLeftCorner<2, 2>();
    Eigen::LDLT<Eigen::Matrix2d> ldlt(A2);
    if (ldlt.info() == Eigen::Success && ldlt.rcond() > kMinRcond) {
      const Eigen::Vector2d c = ldlt.solve(rhs.head<2>());
      s.elevation = b_ref + c[0] + c[1] * q0;
      s.gradient = Vec2(c[1] / h_, 0.0);
      s.order = 1;
      return s;
    }
  }
  s.elevation = b_ref + rhs[0] / s.shepard_sum;
  return s;
}

}  // namespace sphflood::terrain
