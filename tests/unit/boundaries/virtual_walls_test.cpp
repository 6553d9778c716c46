// VirtualWalls: generation, corner and merge rules, bucket lookup; MVBP ghosts and their state.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

using sphflood::kPi;
using sphflood::Vec2;
using namespace sphflood::boundaries;

namespace {

WallPolyline open_line(std::vector<Vec2> pts, FluidSide side = FluidSide::kLeft) {
  return WallPolyline{std::move(pts), false, side};
}

WallPolyline unit_square(bool counter_clockwise, FluidSide side) {
  std::vector<Vec2> pts{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  if (!counter_clockwise) std::reverse(pts.begin(), pts.end());
  return WallPolyline{pts, true, side};
}

// Index of the virtual particle at x, or -1.
int find_at(const VirtualWalls& walls, const Vec2& x, double tol = 1e-12) {
  for (std::size_t v = 0; v < walls.size(); ++v)
    if ((walls[v].x - x).norm() < tol) return static_cast<int>(v);
  return -1;
}

FluidPoint fluid(const Vec2& x, const Vec2& v, double h = 1.2, double h0 = 1.2, double m0 = 1.0) {
  return FluidPoint{x, v, h, h0, m0};
}

}  // namespace

TEST(VirtualWalls, StraightSegmentIsCutIntoEqualPieces) {
  // L = 2.1, dx_v = 0.25: N = round(8.4) = 8 pieces of 0.2625 m, 9 particles.
  const VirtualWalls walls({open_line({{0, 0}, {2.1, 0}})}, 0.25);
  ASSERT_EQ(walls.size(), 9u);
  std::vector<double> xs;
  for (const auto& p : walls.particles()) {
    EXPECT_NEAR(p.n.x(), 0.0, 1e-15);
    EXPECT_NEAR(p.n.y(), 1.0, 1e-15);  // left of +x travel
    EXPECT_DOUBLE_EQ(p.dx, 2.1 / 8);
    EXPECT_FALSE(p.corner_extension);
    xs.push_back(p.x.x());
  }
  std::sort(xs.begin(), xs.end());
  for (std::size_t k = 0; k < xs.size(); ++k) EXPECT_NEAR(xs[k], k * 2.1 / 8, 1e-12);

  const VirtualWalls right({open_line({{0, 0}, {2.1, 0}}, FluidSide::kRight)}, 0.25);
  for (const auto& p : right.particles()) EXPECT_NEAR(p.n.y(), -1.0, 1e-15);
}

TEST(VirtualWalls, SquareCornersGetExtraParticlesAndNoDuplicates) {
  const double dx_v = 0.25;
  // Counter-clockwise with fluid on the left and clockwise with fluid on the right are the same
  // box with the fluid inside.
  for (const auto& line :
       {unit_square(true, FluidSide::kLeft), unit_square(false, FluidSide::kRight)}) {
    const VirtualWalls walls({line}, dx_v);
    // 4 sides x 4 pieces: 16 particles on the walls (the 4 corners shared, not doubled),
    // plus 2 extension particles per corner.
    ASSERT_EQ(walls.size(), 24u);
    for (std::size_t a = 0; a < walls.size(); ++a) {
      EXPECT_NEAR(walls[a].n.norm(), 1.0, 1e-14);
      for (std::size_t b = a + 1; b < walls.size(); ++b)
        EXPECT_GE((walls[a].x - walls[b].x).norm(), 0.5 * dx_v);
    }
    // Corners carry the bisector normal, pointing into the box.
    const Vec2 corners[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    for (const Vec2& c : corners) {
      const int v = find_at(walls, c);
      ASSERT_GE(v, 0);
      const Vec2 expected = (Vec2(0.5, 0.5) - c).normalized();
      EXPECT_NEAR((walls[v].n - expected).norm(), 0.0, 1e-14);
      EXPECT_DOUBLE_EQ(walls[v].dx, dx_v);
    }
    // Extensions continue each side one spacing past the corner and keep its normal.
    struct Ext { Vec2 x, n; };
    const Ext ext[8] = {{{1.25, 0}, {0, 1}},  {{1, -0.25}, {-1, 0}}, {{1, 1.25}, {-1, 0}},
                        {{1.25, 1}, {0, -1}}, {{-0.25, 1}, {0, -1}}, {{0, 1.25}, {1, 0}},
                        {{0, -0.25}, {1, 0}}, {{-0.25, 0}, {0, 1}}};
    int extensions = 0;
    for (const auto& p : walls.particles()) extensions += p.corner_extension ? 1 : 0;
    EXPECT_EQ(extensions, 8);
    for (const Ext& e : ext) {
      const int v = find_at(walls, e.x);
      ASSERT_GE(v, 0) << e.x.transpose();
      EXPECT_TRUE(walls[v].corner_extension);
      EXPECT_NEAR((walls[v].n - e.n).norm(), 0.0, 1e-14);
    }
  }
}

TEST(VirtualWalls, ReflexCornersAreNotExtended) {
  // Counter-clockwise square with the fluid on the right: an island in the fluid; its corners
  // are 270 deg on the fluid side.
  const VirtualWalls walls({unit_square(true, FluidSide::kRight)}, 0.25);
  EXPECT_EQ(walls.size(), 16u);
  const int v = find_at(walls, Vec2(0, 0));
  ASSERT_GE(v, 0);
  EXPECT_NEAR((walls[v].n - Vec2(-1, -1).normalized()).norm(), 0.0, 1e-14);
}

TEST(VirtualWalls, MergeRuleJoinsCloseParticlesOfDifferentPolylines) {
  // Two open walls meeting at (1, 0): the two end particles merge into one with the mean normal.
  const VirtualWalls walls({open_line({{0, 0}, {1, 0}}), open_line({{1, 0}, {1, 1}})}, 0.25);
  EXPECT_EQ(walls.size(), 9u);
  const int v = find_at(walls, Vec2(1, 0));
  ASSERT_GE(v, 0);
  EXPECT_NEAR((walls[v].n - Vec2(-1, 1).normalized()).norm(), 0.0, 1e-14);

  // Slightly apart (0.05 < 0.5 min dx_v = 0.119): still merged, the first one is kept.
  const VirtualWalls near({open_line({{0, 0}, {1, 0}}), open_line({{1.05, 0}, {2, 0}})}, 0.25);
  EXPECT_EQ(near.size(), 9u);
  EXPECT_GE(find_at(near, Vec2(1, 0)), 0);
  EXPECT_LT(find_at(near, Vec2(1.05, 0)), 0);

  // The two faces of a zero-thickness wall have opposite normals and must both stay.
  const VirtualWalls thin({open_line({{0, 0}, {1, 0}}), open_line({{1, 0}, {0, 0}})}, 0.25);
  EXPECT_EQ(thin.size(), 10u);
}

TEST(VirtualWalls, RejectsBadInput) {
  EXPECT_THROW(VirtualWalls({open_line({{0, 0}, {1, 0}})}, 0.0), sphflood::InputError);
  EXPECT_THROW(VirtualWalls({open_line({{0, 0}, {1, 0}})}, -1.0), sphflood::InputError);
  EXPECT_THROW(VirtualWalls({open_line({{0, 0}})}, 0.1), sphflood::InputError);
  EXPECT_THROW(VirtualWalls({open_line({{0, 0}, {0, 0}})}, 0.1), sphflood::InputError);
  EXPECT_THROW(VirtualWalls({WallPolyline{{{0, 0}, {1, 0}, {0, 0}}, true, FluidSide::kLeft}}, 0.1),
               sphflood::InputError);
  EXPECT_THROW(VirtualWalls({open_line({{0, 0}, {NAN, 1}})}, 0.1), sphflood::InputError);
  try {
    VirtualWalls({open_line({{0, 0}, {1, 0}}), open_line({{2, 2}})}, 0.1);
    FAIL();
  } catch (const sphflood::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("polyline 1"), std::string::npos) << e.what();
  }
  EXPECT_EQ(VirtualWalls({}, 0.1).size(), 0u);
}

TEST(VirtualWalls, BucketLookupEqualsBruteForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> coord(-5.0, 5.0), radius(0.0, 3.0);
  std::vector<WallPolyline> lines;
  for (int l = 0; l < 6; ++l) {
    WallPolyline line;
    line.closed = l % 2 == 0;
    for (int k = 0; k < 5; ++k) line.points.emplace_back(coord(rng), coord(rng));
    lines.push_back(line);
  }
  for (const double bucket : {0.0, 0.07, 1.0, 50.0}) {
    const VirtualWalls walls(lines, 0.1, bucket);
    ASSERT_GT(walls.size(), 100u);
    std::vector<std::size_t> found, expected;
    for (int q = 0; q < 300; ++q) {
      const Vec2 p(1.4 * coord(rng), 1.4 * coord(rng));
      const double r = radius(rng);
      found.clear();
      expected.clear();
      walls.find_within(p, r, found);
      for (std::size_t v = 0; v < walls.size(); ++v)
        if ((walls[v].x - p).squaredNorm() < r * r) expected.push_back(v);
      std::sort(found.begin(), found.end());
      ASSERT_EQ(found, expected) << "bucket " << bucket << " query " << q;
    }
    found.clear();
    walls.find_within(Vec2(0, 0), 1e300, found);
    EXPECT_EQ(found.size(), walls.size());
    found.clear();
    walls.find_within(Vec2(NAN, 0), 1.0, found);
    EXPECT_TRUE(found.empty());
  }
}

TEST(MvbpGhosts, AxisAlignedWallIsThePointReflection) {
  const VirtualParticle vp{Vec2(2.0, 0.0), Vec2(0.0, 1.0), 0.5, false};
  // Normal distance 0.3 <= lambda = 0.5: both ghosts are point reflections through x_v.
  const FluidPoint i = fluid(Vec2(2.4, 0.3), Vec2(0.7, -0.2));
  const auto g = mvbp_ghost_pair(vp, i, sphflood::boundaries::WallSlip::kFreeSlip);
  EXPECT_NEAR((g[0].x - (2.0 * vp.x - i.x)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((g[1].x - (4.0 * vp.x - 3.0 * i.x)).norm(), 0.0, 1e-14);
  // Free slip: tangential velocity kept, normal velocity -v_n and -3 v_n.
  EXPECT_NEAR((g[0].v - Vec2(0.7, 0.2)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((g[1].v - Vec2(0.7, 0.6)).norm(), 0.0, 1e-14);
  // No slip: tangential velocity reversed as well.
  const auto ns = mvbp_ghost_pair(vp, i, WallSlip::kNoSlip);
  EXPECT_NEAR((ns[0].v - Vec2(-0.7, 0.2)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((ns[1].v - Vec2(-0.7, 0.6)).norm(), 0.0, 1e-14);
  // m_k = 2.4 (dx_v / h_i) m0 = 2.4 * 0.5 / 1.2 = 1.
  EXPECT_DOUBLE_EQ(g[0].mass, 1.0);
  EXPECT_DOUBLE_EQ(g[1].mass, 1.0);
}

TEST(MvbpGhosts, CapAndMassFollowTheSmoothingLength) {
  const VirtualParticle vp{Vec2(0.0, 0.0), Vec2(1.0, 0.0), 0.5, false};
  // h = 1.5, h0 = 1.2: lambda = 0.5 * 1.5 / 1.2 = 0.625 < r_n = 1.0, so the normal offset is
  // capped at f_k lambda while the tangential offset is still reflected in full.
  const FluidPoint i = fluid(Vec2(1.0, 0.4), Vec2(-0.5, 0.0), 1.5, 1.2, 2.0);
  const auto g = mvbp_ghost_pair(vp, i, WallSlip::kFreeSlip);
  EXPECT_NEAR((g[0].x - Vec2(-0.625, -0.4)).norm(), 0.0, 1e-14);
  EXPECT_NEAR((g[1].x - Vec2(-1.875, -1.2)).norm(), 0.0, 1e-14);
  EXPECT_DOUBLE_EQ(g[0].mass, 2.4 * 0.5 / 1.5 * 2.0);
  // v_n (1 - |x_i - x_k| / |r|) with the formula's full distances.
  const double r = std::hypot(1.0, 0.4);
  EXPECT_NEAR(g[0].v.x(), -0.5 * (1.0 - std::hypot(1.625, 0.8) / r), 1e-14);
  EXPECT_NEAR(g[1].v.x(), -0.5 * (1.0 - std::hypot(2.875, 1.6) / r), 1e-14);
}

TEST(MvbpGhosts, ShortOffsetIsStretched) {
  const VirtualParticle vp{Vec2(0.0, 0.0), Vec2(0.0, 1.0), 0.5, false};
  // |r| = 0.05 < 0.2 dx_v = 0.1: r is stretched to 0.1 along itself.
  const auto g = mvbp_ghost_pair(vp, fluid(Vec2(0.0, 0.05), Vec2(0.0, 1.0)), WallSlip::kFreeSlip);
  EXPECT_NEAR((g[0].x - Vec2(0.0, -0.1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((g[1].x - Vec2(0.0, -0.3)).norm(), 0.0, 1e-15);
  EXPECT_NEAR(g[0].v.y(), -1.0, 1e-14);
  EXPECT_NEAR(g[1].v.y(), -3.0, 1e-14);
  // On the virtual particle itself: along the normal.
  const auto z = mvbp_ghost_pair(vp, fluid(Vec2(0.0, 0.0), Vec2(0.0, 0.0)), WallSlip::kFreeSlip);
  EXPECT_NEAR((z[0].x - Vec2(0.0, -0.1)).norm(), 0.0, 1e-15);
}

TEST(MvbpGhosts, ObliqueWallReflectsAlongTheNormal) {
  const double angle = 30.0 * kPi / 180.0;
  const Vec2 t(std::cos(angle), std::sin(angle)), n(-t.y(), t.x());
  const Vec2 p0(1.0, -2.0);
  const VirtualWalls walls({open_line({p0, p0 + 20.0 * t})}, 0.5);
  const double lambda = 0.5;  // h = h0
  for (const double b : {0.3, 0.9}) {  // inside and beyond the cap
    const FluidPoint i = fluid(p0 + 10.1 * t + b * n, 0.4 * t + 0.3 * n);
    GhostBuffer out;
    const std::size_t made = walls.append_ghosts(i, WallSlip::kFreeSlip, out);
    ASSERT_EQ(made, out.size());
    ASSERT_GE(made, 4u);
    std::size_t expected = 0;
    for (const auto& vp : walls.particles()) {
      if ((vp.x - i.x).norm() >= 2.4) continue;
      for (const auto& g : mvbp_ghost_pair(vp, i, WallSlip::kFreeSlip))
        expected += (g.x - i.x).norm() < 2.4 ? 1 : 0;
    }
    EXPECT_EQ(made, expected);
    for (std::size_t k = 0; k < made; ++k) {
      const VirtualParticle& vp = walls[out.wall[k]];
      const Vec2 xg(out.x[k], out.y[k]);
      const double normal_offset = (xg - vp.x).dot(n);
      // Far side, at f_k min(r_n, lambda) behind the wall; tangential offset reflected.
      const double f = std::abs(normal_offset + std::min(b, lambda)) < 1e-12 ? 1.0 : 3.0;
      EXPECT_NEAR(normal_offset, -f * std::min(b, lambda), 1e-12);
      EXPECT_NEAR((xg - vp.x).dot(t), -f * (i.x - vp.x).dot(t), 1e-12);
      EXPECT_LT((xg - p0).dot(n), 0.0);
      const Vec2 vg(out.u[k], out.v[k]);
      EXPECT_NEAR(vg.dot(t), 0.4, 1e-12);  // free slip
      if (b <= lambda) {
        EXPECT_NEAR(vg.dot(n), -f * 0.3, 1e-12);
      }
      EXPECT_DOUBLE_EQ(out.mass[k], 1.0);
    }
  }
}

TEST(MvbpGhosts, BufferIsReusedWithoutReallocation) {
  const VirtualWalls walls({unit_square(true, FluidSide::kLeft)}, 0.05);
  GhostBuffer out;
  out.reserve(256);
  const double* data = out.x.data();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t largest = 0;
  for (int p = 0; p < 500; ++p) {
    out.clear();
    walls.append_ghosts(fluid(Vec2(u(rng), u(rng)), Vec2(0, 0), 0.06, 0.06), WallSlip::kFreeSlip,
                        out);
    largest = std::max(largest, out.size());
  }
  EXPECT_GT(largest, 0u);
  EXPECT_LE(largest, 256u);
  EXPECT_EQ(out.x.data(), data);
}

TEST(MvbpGhosts, ProbingMakesTheSameGhostsAndBoundsTheNearestWall) {
  const VirtualWalls walls({unit_square(true, FluidSide::kLeft)}, 0.05);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::size_t skipped = 0;
  for (int p = 0; p < 500; ++p) {
    const FluidPoint i = fluid(Vec2(u(rng), u(rng)), Vec2(0.3, -0.2), 0.06, 0.05);
    GhostBuffer plain, probing;
    walls.append_ghosts(i, WallSlip::kNoSlip, plain);
    const double clearance2 = walls.append_ghosts_probing(i, WallSlip::kNoSlip, 0.2, probing);
    EXPECT_EQ(probing.x, plain.x);
    EXPECT_EQ(probing.y, plain.y);
    EXPECT_EQ(probing.u, plain.u);
    EXPECT_EQ(probing.v, plain.v);
    EXPECT_EQ(probing.mass, plain.mass);
    EXPECT_EQ(probing.wall, plain.wall);
    double nearest2 = 0.2 * 0.2;
    for (const auto& vp : walls.particles()) nearest2 = std::min(nearest2, (vp.x - i.x).squaredNorm());
    EXPECT_EQ(clearance2, nearest2);
    // A larger h whose support stays inside the clearance: no ghost, as the caller assumes.
    FluidPoint wider = i;
    wider.h = 0.45 * std::sqrt(clearance2);
    if (wider.h <= i.h) continue;
    GhostBuffer none;
    EXPECT_EQ(walls.append_ghosts(wider, WallSlip::kNoSlip, none), 0u);
    ++skipped;
  }
  EXPECT_GT(skipped, 0u);
}

TEST(MvbpGhosts, ParticlesBehindAFaceGetNoGhostsFromIt) {
  // Fluid outside a unit island; a particle beside the island's right face, below the level of
  // its top face, is behind the top face and its corner: reflecting through them would put
  // ghosts into the fluid above the island, so only the right face makes ghosts.
  const VirtualWalls walls({unit_square(true, FluidSide::kRight)}, 0.1);
  GhostBuffer out;
  const FluidPoint i = fluid(Vec2(1.1, 0.8), Vec2(0, 0), 0.12, 0.12);
  walls.append_ghosts(i, WallSlip::kFreeSlip, out);
  ASSERT_GT(out.size(), 0u);
  for (std::size_t k = 0; k < out.size(); ++k) {
    const VirtualParticle& vp = walls[out.wall[k]];
    EXPECT_GE((i.x - vp.x).dot(vp.n), 0.0);
    EXPECT_NEAR(vp.x.x(), 1.0, 1e-12);
    EXPECT_LT(vp.x.y(), 1.0 - 1e-12);
  }
}

// A fluid particle of a regular lattice (spacing dx, m0 = rho dx^2, h = 1.2 dx) next to a straight
// wall: how much of the fluid missing beyond the wall its ghosts stand for.
TEST(MvbpGhosts, GhostMassReplacesTheMissingFluid) {
  const double dx = 1.0, rho = 1.0, m0 = rho * dx * dx, h = 1.2 * dx, dx_v = 0.5 * dx;
  const VirtualWalls walls({open_line({{-30.0, 0.0}, {30.0, 0.0}})}, dx_v);
  using W = sphflood::kernels::CubicSpline2D;
  const double rho_interior = m0 * sphflood::kernels::lattice_sum<2>(1.2);
  const int reach = 4;
  for (int row = 0; row < 2; ++row) {
    const Vec2 xi(0.5 * dx, (row + 0.5) * dx);
    GhostBuffer out;
    walls.append_ghosts(fluid(xi, Vec2(0, 0), h, h, m0), WallSlip::kFreeSlip, out);
    double ghost_mass = 0.0, rho_ghosts = 0.0;
    for (std::size_t k = 0; k < out.size(); ++k) {
      ghost_mass += out.mass[k];
      rho_ghosts += out.mass[k] * W::value(std::hypot(out.x[k] - xi.x(), out.y[k] - xi.y()), h);
    }
    // The lattice continued through the wall: its sites within the support are the missing fluid.
    double missing_mass = 0.0, rho_fluid = 0.0, rho_missing = 0.0;
    for (int a = -reach; a <= reach; ++a)
      for (int b = -reach; b <= reach; ++b) {
        const Vec2 xj = xi + Vec2(a * dx, b * dx);
        const double w = m0 * W::value((xj - xi).norm(), h);
        if (xj.y() > 0.0) {
          rho_fluid += w;
        } else {
          rho_missing += w;
          if ((xj - xi).norm() < 2.0 * h) missing_mass += m0;
        }
      }
    const double mass_ratio = ghost_mass / missing_mass;
    const double density_ratio = rho_ghosts / rho_missing;
    const double depth_with = (rho_fluid + rho_ghosts) / rho_interior;
    const double depth_without = rho_fluid / rho_interior;
    std::printf("row %d: ghost/missing mass %.4f, ghost/missing density %.4f, rho_i/rho_interior "
                "%.4f with ghosts, %.4f without\n",
                row, mass_ratio, density_ratio, depth_with, depth_without);
    RecordProperty("mass_ratio_row" + std::to_string(row), std::to_string(mass_ratio));
    RecordProperty("density_ratio_row" + std::to_string(row), std::to_string(density_ratio));
    if (row == 0) {
      // First row: the k = 1 ghosts are exactly the mirrored first missing row (spacing 2 dx_v
      // = dx, mass 2.4 dx_v / h m0 = m0); the k = 2 ghosts sit on the second missing row at twice
      // its spacing, so they carry half its mass: 6 m0 of the 8 m0 missing within 2h.
      EXPECT_NEAR(mass_ratio, 0.75, 1e-12);
      EXPECT_NEAR(depth_with, 1.0, 0.01);
    } else {
      EXPECT_GT(mass_ratio, 0.3);
      EXPECT_NEAR(depth_with, 1.0, 0.03);
    }
    EXPECT_LT(std::abs(depth_with - 1.0), std::abs(depth_without - 1.0));
  }
}
