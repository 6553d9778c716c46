// Validation: walls along oblique polylines (MVBP) hold water at rest and contain a dam break.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "record.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using namespace sphflood;

// A square basin of side 20 m rotated by 30 degrees about the origin.
std::vector<Vec2> basin() {
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  std::vector<Vec2> corners;
  for (Vec2 p : {Vec2(-10, -10), Vec2(10, -10), Vec2(10, 10), Vec2(-10, 10)})
    corners.emplace_back(c * p.x() - s * p.y(), s * p.x() + c * p.y());
  return corners;  // counter-clockwise: the fluid is inside (to the left)
}

bool inside(const Vec2& p) {
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  const Vec2 q(c * p.x() + s * p.y(), -s * p.x() + c * p.y());
  return std::abs(q.x()) < 10.0 && std::abs(q.y()) < 10.0;
}

struct BasinResult {
  double max_u = 0.0, worst_escape = 0.0, mass0 = 0.0, mass1 = 0.0, wall_s = 0.0;
  std::size_t particles = 0, outside = 0;
  long steps = 0;
};

BasinResult run_basin(bool dam_break, double t_end) {
  const double dx = 0.5, c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  const boundaries::VirtualWalls walls({boundaries::WallPolyline{basin(), true}}, 0.5 * dx);
  particles::FluidParticles f;
  const double ls = kernels::lattice_sum<2>(1.2);
  // The fluid lattice is aligned with the basin, half a spacing from its walls.
  for (double a = -10 + 0.5 * dx; a < 10; a += dx)
    for (double b = -10 + 0.5 * dx; b < 10; b += dx) {
      const double d = dam_break ? (a < 0 ? 2.0 : 0.5) : 1.0;
      f.add(c * a - s * b, s * a + c * b, kWaterDensity * d * dx * dx / ls, kWaterDensity * d, 1.2 * dx);
    }
  integrate::SimulationConfig config;
  config.virtual_walls = &walls;
  config.calibrate_masses = false;
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config);
  BasinResult r;
  r.mass0 = sim.water_mass();
  sim.advance(t_end);
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.mass1 = sim.water_mass();
  r.particles = sim.fluid_count();
  r.steps = sim.steps();
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    r.max_u = std::max(r.max_u, std::hypot(p.u_full[i], p.v_full[i]));
    if (!inside(Vec2(p.x[i], p.y[i]))) ++r.outside;
  }
  return r;
}

TEST(VirtualWalls, ObliqueBasinHoldsWaterAtRest) {
  const BasinResult r = run_basin(false, 10.0);
  std::printf("MVBP basin at rest (30 deg, dx 0.5 m, 10 s): max|u| %.3e m/s, %zu outside, %zu particles, %ld steps, %.1f s\n",
              r.max_u, r.outside, r.particles, r.steps, r.wall_s);
  validation::record("still water in a basin rotated 30 deg (MVBP walls), 10 s", 2, 0.5, r.particles,
                     r.steps, r.wall_s, "max|u| " + validation::fmt("%.2e", r.max_u) + " m/s", "no particle leaves");
  EXPECT_EQ(r.outside, 0u);
  EXPECT_EQ(r.particles, 1600u);
  EXPECT_LT(r.max_u, 0.05);
}

TEST(VirtualWalls, ObliqueBasinContainsADamBreak) {
  const BasinResult r = run_basin(true, 10.0);
  std::printf("MVBP basin dam break (2|0.5 m, 10 s): max|u| %.3e m/s, %zu outside, %zu particles, %ld steps, %.1f s\n",
              r.max_u, r.outside, r.particles, r.steps, r.wall_s);
  EXPECT_EQ(r.outside, 0u);
  EXPECT_EQ(r.particles, 1600u);
  EXPECT_NEAR(r.mass1, r.mass0, 1e-12 * r.mass0);
}

}  // namespace
