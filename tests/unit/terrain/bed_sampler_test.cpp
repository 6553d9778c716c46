// Bed sampler: exactness for planes (interior, beside nodata holes, at the edge), curvature
// convergence, lattice neighbour ranges.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"

namespace {

using namespace sphflood;
using namespace sphflood::terrain;

// z = a + b x + c y with a large offset, as on real terrain (2500 m above datum).
constexpr double kA = 2500.0, kB = 0.031, kC = -0.017;
double plane(double x, double y) { return kA + kB * x + kC * y; }

// 60 x 40 cells of 5 m with a 4 x 3 nodata hole at columns 30..33, rows 18..20.
Dem plane_dem_with_hole() {
  Dem dem = Dem::from_function(60, 40, 5.0, plane);
  for (int row = 18; row <= 20; ++row)
    for (int col = 30; col <= 33; ++col) dem.valid[dem.index(col, row)] = 0;
  return dem;
}

void expect_plane_exact(const BedSampler& sampler, const Vec2& p, const std::string& where) {
  const BedSample s = sampler.sample(p);
  ASSERT_TRUE(s.inside()) << where;
  const double z = plane(p.x(), p.y());
  EXPECT_NEAR(s.elevation, z, 1e-9 * std::abs(z)) << where << " at " << p.transpose();
  const double g = std::hypot(kB, kC);
  EXPECT_NEAR(s.gradient.x(), kB, 1e-9 * g) << where << " at " << p.transpose();
  EXPECT_NEAR(s.gradient.y(), kC, 1e-9 * g) << where << " at " << p.transpose();
}

TEST(BedSampler, PlaneExactAtInteriorPoints) {
  const Dem dem = plane_dem_with_hole();
  const BedParticles bed(dem, Roughness{});
  const BedSampler sampler(bed);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(20.0, 130.0), uy(20.0, 70.0);  // away from the hole
  for (int k = 0; k < 200; ++k) expect_plane_exact(sampler, Vec2(ux(rng), uy(rng)), "interior");
}

TEST(BedSampler, PlaneExactBesideNodataHoleAndRasterEdge) {
  const Dem dem = plane_dem_with_hole();
  const BedParticles bed(dem, Roughness{});
  const BedSampler sampler(bed);
  const double h = bed.smoothing_length();
  // The hole spans x in [150, 170], y in [95, 110] (local coordinates, rows counted from the
  // top of a 200 m high raster). Points in a band of 2 h_b around it, outside it.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0 * h, 2.0 * h);
  int tested = 0;
  while (tested < 200) {
    const Vec2 p(160.0 + 1.5 * u(rng), 102.5 + 1.5 * u(rng));
    const bool in_hole = p.x() > 150.0 && p.x() < 170.0 && p.y() > 95.0 && p.y() < 110.0;
    if (in_hole) continue;
    expect_plane_exact(sampler, p, "beside hole");
    ++tested;
  }
  // Within 2 h_b of the raster edge, corners included.
  std::uniform_real_distribution<double> along_x(0.0, 300.0), along_y(0.0, 200.0), in(0.0, 2.0 * h);
  for (int k = 0; k < 50; ++k) {
    expect_plane_exact(sampler, Vec2(along_x(rng), in(rng)), "bottom edge");
    expect_plane_exact(sampler, Vec2(along_x(rng), 200.0 - in(rng)), "top edge");
    expect_plane_exact(sampler, Vec2(in(rng), along_y(rng)), "left edge");
    expect_plane_exact(sampler, Vec2(300.0 - in(rng), along_y(rng)), "right edge");
  }
  expect_plane_exact(sampler, Vec2(0.5, 0.5), "corner");
}

TEST(BedSampler, OutsideTheBedCloudIsReported) {
  const Dem dem = Dem::from_function(10, 10, 1.0, plane);
  const BedParticles bed(dem, Roughness{});
  const BedSampler sampler(bed);
  EXPECT_FALSE(sampler.sample(Vec2(-10.0, 5.0)).inside());
  EXPECT_FALSE(sampler.sample(Vec2(5.0, 40.0)).inside());
  EXPECT_TRUE(sampler.sample(Vec2(5.0, 5.0)).inside());
}

TEST(BedSampler, ShepardManningIsExactForConstantAndBounded) {
  Dem dem = Dem::from_function(20, 20, 2.0, plane);
  Roughness r;
  r.per_cell.resize(dem.cell_count());
  for (int row = 0; row < 20; ++row)
    for (int col = 0; col < 20; ++col) r.per_cell[dem.index(col, row)] = col < 10 ? 0.02 : 0.06;
  const BedParticles bed(dem, r);
  const BedSampler sampler(bed);
  EXPECT_NEAR(sampler.sample(Vec2(5.0, 20.0)).manning, 0.02, 1e-15);
  EXPECT_NEAR(sampler.sample(Vec2(35.0, 20.0)).manning, 0.06, 1e-15);
  const double mid = sampler.sample(Vec2(20.0, 20.0)).manning;
  EXPECT_GT(mid, 0.02);
  EXPECT_LT(mid, 0.06);
}

// Largest curvature-tensor error over interior sample points, relative to the largest exact
// curvature norm over those points.
template <class Surface, class Hessian>
double curvature_error(double dx, BedOperator op, Surface z, Hessian H) {
  const double L = 200.0;
  const int n = static_cast<int>(std::lround(L / dx));
  const Dem dem = Dem::from_function(n, n, dx, z);
  const BedParticles bed(dem, Roughness{});
  const BedSampler sampler(bed, op);
  double worst = 0.0, scale = 0.0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(60.0, 140.0);
  for (int k = 0; k < 200; ++k) {
    const Vec2 p(u(rng), u(rng));
    const Mat2 exact = H(p.x(), p.y());
    worst = std::max(worst, (sampler.sample(p).curvature - exact).norm());
    scale = std::max(scale, exact.norm());
  }
  return worst / scale;
}

TEST(BedSampler, ParaboloidCurvature) {
  // b = (x - 100)^2 / 400 + (y - 100)^2 / 200 + (x - 100)(y - 100) / 800.
  const auto z = [](double x, double y) {
    const double X = x - 100, Y = y - 100;
    return X * X / 400 + Y * Y / 200 + X * Y / 800;
  };
  const auto H = [](double, double) {
    Mat2 m;
    m << 2.0 / 400, 1.0 / 800, 1.0 / 800, 2.0 / 200;
    return m;
  };
  // MLS reproduces every quadratic: exact at every resolution (round-off only).
  for (double dx : {8.0, 4.0, 2.0})
    EXPECT_LT(curvature_error(dx, BedOperator::kMls, z, H), 1e-8) << "dx = " << dx;
  // Formulation §3's SPH curvature at points off the bed lattice (where fluid particles are)
  // keeps the first-order part of b_b - b_i, which no longer cancels by symmetry: its error
  // grows like |grad b| / h. Measured 2.6 (dx 8) and 9.0 (dx 2) relative. This is why `mls` is
  // the default; the assertion documents that the SPH form does not converge here.
  const double e8 = curvature_error(8.0, BedOperator::kSph, z, H);
  const double e2 = curvature_error(2.0, BedOperator::kSph, z, H);
  std::printf("sph operator, paraboloid curvature error: %.3g (dx 8) %.3g (dx 2)\n", e8, e2);
  EXPECT_GT(e2, e8);
}

TEST(BedSampler, CurvatureConvergesOnSmoothTerrain) {
  // b = 5 sin(2 pi x / 100) cos(2 pi y / 150): measured errors 0.0176, 0.00436, 0.0011 at
  // dx = 4, 2, 1 m (observed order 2.02, 1.98).
  const double kx = 2 * kPi / 100, ky = 2 * kPi / 150;
  const auto z = [=](double x, double y) { return 5 * std::sin(kx * x) * std::cos(ky * y); };
  const auto H = [=](double x, double y) {
    Mat2 m;
    m << -5 * kx * kx * std::sin(kx * x) * std::cos(ky * y),
        -5 * kx * ky * std::cos(kx * x) * std::sin(ky * y),
        -5 * kx * ky * std::cos(kx * x) * std::sin(ky * y),
        -5 * ky * ky * std::sin(kx * x) * std::cos(ky * y);
    return m;
  };
  const double e4 = curvature_error(4.0, BedOperator::kMls, z, H);
  const double e2 = curvature_error(2.0, BedOperator::kMls, z, H);
  const double e1 = curvature_error(1.0, BedOperator::kMls, z, H);
  const double order1 = std::log2(e4 / e2), order2 = std::log2(e2 / e1);
  std::printf("mls curvature error: %.3g %.3g %.3g (dx 4, 2, 1 m), observed order %.2f %.2f\n",
              e4, e2, e1, order1, order2);
  // Second-order method: accept an observed order of at least 1.8 on both refinements.
  EXPECT_GT(order1, 1.8);
  EXPECT_GT(order2, 1.8);
}

// The full-support shortcut (samples whose support is full solve the quadratic fit by 3 x 3
// blocks without its condition bound) agrees with the Cholesky solution to round-off: on rough
// terrain (2500 m +- 20 m) with a nodata hole, sampled everywhere (interior, beside the hole,
// at the raster edge, beyond it), the same fit order and Manning value everywhere, and the
// elevation, gradient and curvature equal to round-off. Measured on these 3000 samples (1822 of
// them differ in some bit): at most 4.55e-13 m in elevation (one ulp of 2500 m), 1.8e-15 in
// slope and 1.3e-15 1/m in curvature; the bounds below leave a factor of about 10, and are
// still 1e-12 of the MLS truncation error on this terrain (see the convergence test above).
TEST(BedSampler, FullSupportShortcutAgreesToRoundOff) {
  Dem dem = Dem::from_function(60, 40, 5.0, [](double x, double y) {
    return 2500.0 + 20.0 * std::sin(x / 17.0) * std::cos(y / 13.0) + 0.05 * x * y / 10.0;
  });
  for (int row = 18; row <= 20; ++row)
    for (int col = 30; col <= 33; ++col) dem.valid[dem.index(col, row)] = 0;
  const BedParticles bed(dem, Roughness{0.03, {}, "constant"});
  const BedSampler fast(bed);
  BedSampler plain(bed);
  plain.disable_full_support_shortcut();
  ASSERT_TRUE(fast.full_support_shortcut());  // kappa_b 1.2 on square cells
  ASSERT_FALSE(plain.full_support_shortcut());
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> ux(-10.0, 310.0), uy(-10.0, 210.0);
  double de = 0.0, dg = 0.0, dk = 0.0;
  int differ = 0;
  for (int k = 0; k < 3000; ++k) {
    const Vec2 p(ux(rng), uy(rng));
    const BedSample a = fast.sample(p), b = plain.sample(p);
    ASSERT_EQ(a.order, b.order) << p.transpose();
    EXPECT_EQ(a.manning, b.manning) << p.transpose();
    de = std::max(de, std::abs(a.elevation - b.elevation));
    dg = std::max(dg, (a.gradient - b.gradient).cwiseAbs().maxCoeff());
    dk = std::max(dk, (a.curvature - b.curvature).cwiseAbs().maxCoeff());
    differ += a.elevation != b.elevation || a.gradient != b.gradient;
  }
  std::printf("shortcut against Cholesky: max |d elevation| %.3g m, |d slope| %.3g, |d curvature| %.3g 1/m, %d of 3000 differ\n",
              de, dg, dk, differ);
  EXPECT_LT(de, 5e-12);
  EXPECT_LT(dg, 2e-14);
  EXPECT_LT(dk, 1.5e-14);
  EXPECT_GT(differ, 0);  // the shortcut was taken (it rounds differently from the Cholesky solve)
}

// Where a full support holds too few bed particles for a quadratic fit (kappa_b 0.5: radius one
// spacing, 4 or 5 particles), the bound cannot be known in advance and the shortcut is off.
TEST(BedSampler, FullSupportShortcutOffWhereTheSupportIsThin) {
  const Dem dem = Dem::from_function(20, 20, 5.0, plane);
  const BedParticles thin(dem, Roughness{}, 0.5);
  EXPECT_FALSE(BedSampler(thin).full_support_shortcut());
  EXPECT_FALSE(BedSampler(BedParticles(dem, Roughness{}), BedOperator::kSph).full_support_shortcut());
}

TEST(BedParticles, CellRangeCoversEveryParticleInReach) {
  const Dem dem = Dem::from_function(30, 20, 3.0, plane);
  const BedParticles bed(dem, Roughness{});
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-10.0, 100.0), uy(-10.0, 70.0);
  const double radius = 2.0 * bed.smoothing_length();
  for (int k = 0; k < 300; ++k) {
    const Vec2 p(ux(rng), uy(rng));
    int c0, c1, r0, r1;
    bed.cell_range(p, radius, c0, c1, r0, r1);
    for (int row = 0; row < bed.height(); ++row)
      for (int col = 0; col < bed.width(); ++col) {
        const bool near = (bed.position(col, row) - p).norm() < radius;
        const bool in_range = col >= c0 && col <= c1 && row >= r0 && row <= r1;
        if (near) {
          EXPECT_TRUE(in_range) << p.transpose() << " col " << col << " row " << row;
        }
      }
  }
}

TEST(BedParticles, SmoothingLengthAndAreaFollowFormulation) {
  const Dem dem = Dem::from_function(10, 10, 4.0, plane);
  const BedParticles bed(dem, Roughness{}, 1.5);
  EXPECT_DOUBLE_EQ(bed.smoothing_length(), 6.0);  // kappa_b (dx + dy) / 2
  EXPECT_DOUBLE_EQ(bed.area(), 16.0);
  EXPECT_EQ(bed.count(), 100u);
}

}  // namespace
