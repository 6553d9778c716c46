// The force pass's pair terms (swe/pair_terms.hpp) on two particles, against values worked out
// by hand from formulation §2.2-2.5, and the pair layer's geometry (swe/pair_loop.hpp).
#include "sphflood/swe/pair_terms.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <vector>

#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/swe/pair_geometry.hpp"

namespace sphflood::swe {
namespace {

// i at the origin, j at (0.8, -0.6): x_ij = (-0.8, 0.6), r = 1, r^2 = 1 (eta^2 = 0 below unless
// said); the kernel factors are set by hand, the terms take them as given.
PairGeometryTerms geometry() { return {-0.8, 0.6, 1.0, 1.0, -0.5, -0.25}; }

PairSide side(double u, double v, double depth, double speed, double pressure, double mass, double h) {
  PairSide s;
  s.u = u;
  s.v = v;
  s.depth = depth;
  s.speed = speed;
  s.pressure = pressure;
  s.mass = mass;
  s.h = h;
  s.guard = h;
  s.volume = mass / (kWaterDensity * depth);
  return s;
}

TEST(PairTerms, LaxFriedrichsIsMinusCBarWOverRhoBarRoot) {
  // c_bar = max(3, 2) = 3, rho_bar = 1000 (1 + 3) / 2 = 2000, sqrt(r^2 + eta^2) = sqrt(1 + 3) = 2,
  // w = -0.4: Pi = -3 (-0.4) / (2000 2) = 3e-4, for an approaching pair and a receding one alike.
  const PairSide i = side(0, 0, 1.0, 3.0, 0, 1, 1), j = side(0, 0, 3.0, 2.0, 0, 1, 1);
  EXPECT_DOUBLE_EQ(lax_friedrichs(i, j, geometry(), -0.4, 3.0), 3e-4);
  EXPECT_DOUBLE_EQ(lax_friedrichs(i, j, geometry(), 0.4, 3.0), -3e-4);
  EXPECT_DOUBLE_EQ(lax_friedrichs(j, i, geometry(), -0.4, 3.0), 3e-4);  // symmetric in i and j
}

TEST(PairTerms, MonaghanActsOnApproachingPairsOnly) {
  // h_bar = (1 + 3) / 2 = 2, mu = 2 (-0.4) / (1 + 3) = -0.2, Pi = -2 3 (-0.2) / 2000 = 6e-4.
  const PairSide i = side(0, 0, 1.0, 3.0, 0, 1, 1.0), j = side(0, 0, 3.0, 2.0, 0, 1, 3.0);
  EXPECT_DOUBLE_EQ(monaghan(i, j, geometry(), -0.4, 3.0, 2.0), 6e-4);
  EXPECT_EQ(monaghan(i, j, geometry(), 0.4, 3.0, 2.0), 0.0);
  EXPECT_EQ(monaghan(i, j, geometry(), 0.0, 3.0, 2.0), 0.0);
}

TEST(PairTerms, PairForceWeighsEachHalfWithItsOwnKernel) {
  // m_j [(p_i + Pi/2) dw_i + (p_j + Pi/2) dw_j] = 2 [(0.5 + 0.5)(-0.5) + (0.25 + 0.5)(-0.25)] = -1.375
  const PairSide i = side(0, 0, 1, 1, 0.5, 1.0, 1), j = side(0, 0, 1, 1, 0.25, 2.0, 1);
  EXPECT_DOUBLE_EQ(pair_force(i, j, geometry(), 1.0), -1.375);
  // Its depth part alone: 2 (0.5 (-0.5) + 0.25 (-0.25)) = -0.625; Pi_ij alone is the rest.
  EXPECT_DOUBLE_EQ(depth_force(i, j, geometry()), -0.625);
  EXPECT_DOUBLE_EQ(pair_force(i, j, geometry(), 1.0) - depth_force(i, j, geometry()), 2 * 0.5 * (-0.75));
  // In the balanced form (no pressure factors) at rest only Pi_ij is left, here 0.
  const PairSide bi = side(0, 0, 1, 1, 0.0, 1.0, 1), bj = side(0, 0, 1, 1, 0.0, 2.0, 1);
  EXPECT_EQ(pair_force(bi, bj, geometry(), 0.0), 0.0);
}

TEST(PairTerms, ClumpingGuardRepelsInsideItsRadiusOnly) {
  // r_c = 0.4 (1 + 1) / 2 = 0.4; at r = 0.2, q = 0.5; 2 m_j / (m_i + m_j) = 2 3 / 4 = 1.5,
  // d_bar = (1 + 3) / 2 = 2: 1.5 g 2 0.25 / (0.4 0.2) = 9.375 g.
  const PairSide i = side(0, 0, 1.0, 1, 0, 1.0, 1.0), j = side(0, 0, 3.0, 1, 0, 3.0, 1.0);
  PairGeometryTerms g = geometry();
  g.r = 0.2;
  EXPECT_DOUBLE_EQ(clumping_guard(i, j, g, 0.4), 9.375 * kGravity);
  g.r = 0.4;
  EXPECT_EQ(clumping_guard(i, j, g, 0.4), 0.0);
  g.r = 0.2;
  EXPECT_EQ(clumping_guard(i, j, g, 0.0), 0.0);  // guard off
  // Momentum: m_i times i's coefficient equals m_j times j's (the pair pushes both alike).
  EXPECT_DOUBLE_EQ(i.mass * clumping_guard(i, j, g, 0.4), j.mass * clumping_guard(j, i, g, 0.4));
}

TEST(PairTerms, ContinuityIsVolumeTimesVelocityDifferenceDotGradient) {
  // V_j dw_i (v_i - v_j) . x_ij = V_j (-0.5) ((1 - 0)(-0.8) + (0 - 2)(0.6)) = V_j (-0.5)(-2) = V_j.
  const PairSide i = side(1, 0, 1, 1, 0, 1, 1), j = side(0, 2, 0.5, 1, 0, 1, 1);
  EXPECT_DOUBLE_EQ(continuity(i, j, geometry()), j.volume);
}

TEST(PairTerms, MusclJumpVanishesWhereSmoothAndKeepsJumps) {
  EXPECT_EQ(muscl_jump(1.0, 0.0, 1.0, 1.0), 0.0);    // psi = 1 both sides: the states meet
  EXPECT_EQ(muscl_jump(1.0, 0.0, 0.0, 0.0), 1.0);    // flat slopes: the whole jump
  EXPECT_EQ(muscl_jump(1.0, 0.0, -1.0, 2.0), 0.5);   // i limited to 0, j to 1: 1 - (0 + 0.5)
  EXPECT_EQ(muscl_jump(1e-6, 0.0, 1e-6, 1e-6), 1e-6);  // round-off difference: kept, damped
  EXPECT_EQ(limited(0.3, -1.0), 0.0);
  EXPECT_EQ(limited(-0.3, -1.0), -0.3);
}

TEST(PairLoop, EitherSupportKeepsPairsWithinEitherLengthAndTheirKernelGradients) {
  using K = kernels::CubicSpline<2>;
  // Row 0 at the origin with h = 1; row 1 at r = 1.5 (inside 2 h_0), row 2 at r = 3 with h = 2
  // (outside 2 h_0, inside 2 h_2), row 3 at r = 5 (outside both), row 4 at the same point.
  const std::vector<double> x{0, 1.5, 0, 5, 0}, y{0, 0, 3, 0, 0}, h{1, 1, 2, 1, 1};
  std::vector<double> inv_h, dw_scale;
  for (const double hh : h) {
    const K::AtH k(hh);
    inv_h.push_back(k.inv_h);
    dw_scale.push_back(k.dw_scale);
  }
  const std::vector<std::size_t> offsets{0, 4, 4, 4, 4, 4}, ghost_offsets(6, 0);
  const std::vector<neighbors::Index> pairs{1, 2, 3, 4};
  const PairGeometry<2> geometry({x.data(), y.data(), h.data(), inv_h.data(), dw_scale.data(), offsets.data(),
                                  pairs.data(), nullptr, nullptr, ghost_offsets.data()});
  PairScratch<PairGeometry<2>::kEitherColumns> scratch;
  SupportPairs keep;
  keep.fit(5, 4);
  const RowPairs p = geometry.either_support(0, scratch, &keep);
  ASSERT_EQ(p.count, 2u);
  EXPECT_EQ(p.j[0], 1u);
  EXPECT_EQ(p.j[1], 2u);
  EXPECT_EQ(p.dx[0], -1.5);
  EXPECT_EQ(p.r[1], 3.0);
  EXPECT_NEAR(p.dwi[0], K::derivative(1.5, 1.0) / 1.5, 1e-15);
  EXPECT_NEAR(p.dwj[0], K::derivative(1.5, 1.0) / 1.5, 1e-15);
  EXPECT_EQ(p.dwi[1], 0.0);  // beyond 2 h_0
  EXPECT_NEAR(p.dwj[1], K::derivative(3.0, 2.0) / 3.0, 1e-15);
  const SupportPairsView kept = keep.view();
  EXPECT_EQ(kept.count[0], 2u);
  EXPECT_EQ(kept.index[1], 2u);
  EXPECT_EQ(kept.gradient[1], 0.5 * (p.dwi[1] + p.dwj[1]));
}

TEST(PairLoop, ForEachRowVisitsEveryRowOnce) {
  const std::size_t rows = 3 * kRowsPerTask + 7;  // above kParallelMin: the threads share them
  std::vector<std::atomic<int>> seen(rows);
  for_each_row<NoScratch>(rows, [&](std::size_t i, NoScratch&) { seen[i].fetch_add(1); });
  for (std::size_t i = 0; i < rows; ++i) ASSERT_EQ(seen[i].load(), 1) << i;
}

}  // namespace
}  // namespace sphflood::swe
