// Basic numeric types shared by every module: SI units, double precision, small fixed-size vectors.
#pragma once

#include <Eigen/Core>

namespace sphflood {

using Real = double;
using Vec2 = Eigen::Matrix<Real, 2, 1>;
using Mat2 = Eigen::Matrix<Real, 2, 2>;

inline constexpr Real kGravity = 9.81;         // m s^-2, formulation §11
inline constexpr Real kWaterDensity = 1000.0;  // kg m^-3, formulation §11
inline constexpr Real kPi = 3.14159265358979323846;

}  // namespace sphflood
