// Periodic ghosts of SweSolver and periodic runs of Simulation: lattice density, row sources,
// uniform flows over many crossings, a lake at rest in a periodic channel with side walls.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <utility>
#include <vector>

#include "sphflood/core/error.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using namespace sphflood;

constexpr double kKappa = 1.2;  // h0 = kappa dx

// A lattice at the cell centres of [x_lo, x_lo + nx dx) x [y_lo, y_lo + ny dx) (ny = 1 and
// y = 0 in 1-D) with lattice-sum masses m = rho_w d dx^dim / S_dim(kappa): on an unbounded
// lattice the summation depth is exactly d with h = h0, no calibration needed.
particles::FluidParticles lattice(int dim, double x_lo, int nx, double y_lo, int ny, double dx,
                                  double depth, double u, double v) {
  const double s = dim == 1 ? kernels::lattice_sum<1>(kKappa) : kernels::lattice_sum<2>(kKappa);
  const double volume = dim == 1 ? dx : dx * dx;
  particles::FluidParticles f;
  for (int a = 0; a < nx; ++a)
    for (int b = 0; b < (dim == 1 ? 1 : ny); ++b) {
      const double y = dim == 1 ? 0.0 : y_lo + (b + 0.5) * dx;
      f.add(x_lo + (a + 0.5) * dx, y, kWaterDensity * depth * volume / s, kWaterDensity * depth,
            kKappa * dx);
      f.u.back() = u;
      f.v.back() = dim == 1 ? 0.0 : v;
    }
  return f;
}

boundaries::PeriodicBox periodic_box(bool x, double x_lo, double x_hi, bool y, double y_lo,
                                     double y_hi) {
  boundaries::PeriodicBox b;
  b.x = x, b.x_lo = x_lo, b.x_hi = x_hi;
  b.y = y, b.y_lo = y_lo, b.y_hi = y_hi;
  return b;
}

// --- the solver's ghosts --------------------------------------------------------------------

TEST(PeriodicGhosts, RejectsWallsOnAPeriodicAxisAndYIn1D) {
  swe::SweParameters p;
  boundaries::MirrorWalls walls;
  walls.x_min = 0.0;
  swe::SweSolver solver(p, walls, nullptr);
  EXPECT_THROW(solver.set_periodic(periodic_box(true, 0, 10, false, 0, 0)), InputError);
  EXPECT_NO_THROW(solver.set_periodic(periodic_box(false, 0, 0, true, 0, 10)));
  EXPECT_THROW(solver.set_periodic(periodic_box(false, 0, 0, true, 5, 5)), InputError);
  walls = boundaries::MirrorWalls{};
  walls.y_max = 3.0;
  swe::SweSolver solver_y(p, walls, nullptr);
  EXPECT_THROW(solver_y.set_periodic(periodic_box(false, 0, 0, true, 0, 10)), InputError);
  p.dim = 1;
  swe::SweSolver solver_1d(p, boundaries::MirrorWalls{}, nullptr);
  EXPECT_THROW(solver_1d.set_periodic(periodic_box(false, 0, 0, true, 0, 10)), InputError);
  EXPECT_NO_THROW(solver_1d.set_periodic(periodic_box(true, 0, 10, false, 0, 0)));
}

TEST(PeriodicGhosts, PrepareRejectsParticlesOutsideAndPeriodsShorterThanTheReach) {
  swe::SweParameters p;
  swe::SweSolver solver(p, boundaries::MirrorWalls{}, nullptr);
  solver.set_periodic(periodic_box(true, 0, 10, true, 0, 10));
  auto f = lattice(2, 0.0, 20, 0.0, 20, 0.5, 1.0, 0.0, 0.0);
  EXPECT_NO_THROW(solver.prepare(f, false));
  auto outside = f;
  solver.strip_ghosts(outside);
  outside.x[7] = 10.0;  // x_hi itself is outside [lo, hi)
  EXPECT_THROW(solver.prepare(outside, false), InputError);
  // Reach 2 * 1.3 * 0.6 m = 1.56 m > a 1.5 m period.
  swe::SweSolver narrow(p, boundaries::MirrorWalls{}, nullptr);
  narrow.set_periodic(periodic_box(true, 0, 1.5, false, 0, 0));
  auto g = lattice(2, 0.0, 3, 0.0, 8, 0.5, 1.0, 0.0, 0.0);
  EXPECT_THROW(narrow.prepare(g, false), InputError);
}

// Periodic x on [0, 5), no-slip mirror walls at y = 0 and y = 3: every ghost is classified by
// its position, and row_source, positions and velocities must match that classification.
TEST(PeriodicGhosts, RowSourceMapsPeriodicImagesToSourcesAndMirrorsToMinusOne) {
  swe::SweParameters p;
  boundaries::MirrorWalls walls;
  walls.y_min = 0.0;
  walls.y_max = 3.0;
  walls.slip = boundaries::WallSlip::kNoSlip;
  swe::SweSolver solver(p, walls, nullptr);
  const double L = 5.0;
  solver.set_periodic(periodic_box(true, 0.0, L, false, 0, 0));
  auto f = lattice(2, 0.0, 10, 0.0, 6, 0.5, 1.0, 0.0, 0.0);
  const std::size_t n = f.size();
  for (std::size_t i = 0; i < n; ++i) {
    f.u[i] = f.u_full[i] = 0.7 + 0.01 * i;
    f.v[i] = f.v_full[i] = 0.3;
  }
  solver.prepare(f, false);
  ASSERT_EQ(solver.fluid_count(), n);
  ASSERT_GT(solver.ghost_count(), 0u);
  const auto rs = solver.row_source();
  ASSERT_EQ(rs.size(), f.size());
  for (std::size_t i = 0; i < n; ++i) EXPECT_EQ(rs[i], static_cast<std::int32_t>(i));
  // The source of each ghost row, recovered from the lattice position modulo the transforms.
  const auto source_of = [&](double x, double y) -> std::size_t {
    double xs = x < 0.0 ? x + L : x >= L ? x - L : x;
    double ys = y < 0.0 ? -y : y > 3.0 ? 6.0 - y : y;
    for (std::size_t i = 0; i < n; ++i)
      if (std::abs(f.x[i] - xs) < 1e-12 && std::abs(f.y[i] - ys) < 1e-12) return i;
    return n;
  };
  std::size_t periodic = 0, mirror = 0, periodic_mirror = 0;
  std::map<std::size_t, int> images_of;
  for (std::size_t g = n; g < f.size(); ++g) {
    const bool beyond_wall = f.y[g] < 0.0 || f.y[g] > 3.0;
    const bool shifted = f.x[g] < 0.0 || f.x[g] >= L;
    const std::size_t s = source_of(f.x[g], f.y[g]);
    ASSERT_LT(s, n) << "ghost " << g << " at (" << f.x[g] << ", " << f.y[g] << ") has no source";
    ++images_of[s];
    if (beyond_wall) {
      EXPECT_EQ(rs[g], -1) << "mirror image " << g;
      EXPECT_EQ(f.u[g], -f.u[s]);  // no slip: the whole velocity reversed
      EXPECT_EQ(f.v[g], -f.v[s]);
      (shifted ? periodic_mirror : mirror) += 1;
    } else {
      ASSERT_TRUE(shifted) << "ghost " << g << " is neither shifted nor mirrored";
      EXPECT_EQ(rs[g], static_cast<std::int32_t>(s)) << "periodic image " << g;
      EXPECT_DOUBLE_EQ(std::abs(f.x[g] - f.x[s]), L);
      EXPECT_EQ(f.y[g], f.y[s]);
      EXPECT_EQ(f.u[g], f.u[s]);  // the same water: velocity unchanged, also under no slip
      EXPECT_EQ(f.v[g], f.v[s]);
      EXPECT_EQ(f.rho[g], f.rho[s]);
      EXPECT_EQ(f.mass[g], f.mass[s]);
      ++periodic;
    }
  }
  // Reach 1.56 m: x columns at 0.25 .. 1.25 and 3.75 .. 4.75 (3 of 10 each side) are shifted,
  // y rows at 0.25 .. 1.25 and 1.75 .. 2.75 (3 of 6 each side) mirrored.
  EXPECT_EQ(periodic, 6u * 6u);
  EXPECT_EQ(mirror, 10u * 6u);
  EXPECT_EQ(periodic_mirror, 6u * 6u);
  // The corner particle (0.25, 0.25), near x = 0 and the wall y = 0 only: its periodic,
  // mirror and periodic-mirror images, exactly three.
  EXPECT_EQ(images_of[source_of(0.25, 0.25)], 3);
  // Stays valid (and unchanged) through refresh_ghosts.
  const std::vector<std::int32_t> before(rs.begin(), rs.end());
  solver.refresh_ghosts(f);
  EXPECT_TRUE(std::equal(before.begin(), before.end(), solver.row_source().begin()));
}

TEST(PeriodicGhosts, DoublyPeriodicCornerGetsThreeTranslatedImages) {
  swe::SweParameters p;
  swe::SweSolver solver(p, boundaries::MirrorWalls{}, nullptr);
  solver.set_periodic(periodic_box(true, 0.0, 5.0, true, 0.0, 4.0));
  auto f = lattice(2, 0.0, 10, 0.0, 8, 0.5, 1.0, 0.0, 0.0);
  const std::size_t n = f.size();
  solver.prepare(f, false);
  const auto rs = solver.row_source();
  ASSERT_EQ(rs.size(), f.size());
  std::size_t corner = n;
  for (std::size_t i = 0; i < n; ++i)
    if (f.x[i] == 0.25 && f.y[i] == 0.25) corner = i;
  ASSERT_LT(corner, n);
  int images = 0;
  for (std::size_t g = n; g < f.size(); ++g) {
    EXPECT_GE(rs[g], 0) << "no mirror in a doubly periodic box";
    if (rs[g] == static_cast<std::int32_t>(corner)) {
      ++images;
      EXPECT_TRUE(f.x[g] == 5.25 || f.x[g] == 0.25) << f.x[g];
      EXPECT_TRUE(f.y[g] == 4.25 || f.y[g] == 0.25) << f.y[g];
    }
  }
  EXPECT_EQ(images, 3);
}

// The sides of a periodic box are not special: the same smooth wave (u and d varying with x)
// in [0, L) and in [-L/2, L/2) - the particle at x >= L/2 of the first is the particle at
// x - L of the second - must give every particle the same acceleration and psi. This needs
// the periodic images to carry their sources' MUSCL gradients (with the plain jump of a
// mirror ghost, the particles near a side would feel more Lax-Friedrichs dissipation).
TEST(PeriodicGhosts, AccelerationsDoNotDependOnWhereTheSidesAre) {
  const double dx = 0.2, L = 20.0, k = 2.0 * kPi / L;
  const auto run = [&](double lo) {
    auto f = lattice(1, 0.0, 100, 0, 1, dx, 1.0, 0.0, 0.0);
    for (std::size_t i = 0; i < f.size(); ++i) {
      const double x = f.x[i];
      const double d = 1.0 + 0.2 * std::cos(k * x + 0.3);
      f.mass[i] *= d;
      f.rho0[i] *= d;
      f.u[i] = 0.8 * std::sin(k * x) + 0.3 * std::sin(2 * k * x);
      if (x >= lo + L) f.x[i] -= L;  // the same point of the periodic domain
    }
    integrate::SimulationConfig config;
    config.swe.dim = 1;
    config.calibrate_masses = false;
    config.periodic = periodic_box(true, lo, lo + L, false, 0, 0);
    const integrate::Simulation sim(std::move(f), config);
    // Index by the particle's lattice position in [0, L), independent of the reordering.
    std::vector<double> a(100), psi(100);
    const auto& p = sim.particles();
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      const double x = p.x[i] < 0.0 ? p.x[i] + L : p.x[i];
      const auto node = static_cast<std::size_t>(std::lround(x / dx - 0.5));
      a[node] = p.ax[i];
      psi[node] = p.psi[i];
    }
    return std::pair{a, psi};
  };
  const auto [a0, psi0] = run(0.0);
  const auto [a1, psi1] = run(-0.5 * L);
  double a_max = 0.0, psi_max = 0.0, da = 0.0, dpsi = 0.0;
  for (std::size_t n = 0; n < a0.size(); ++n) {
    a_max = std::max(a_max, std::abs(a0[n]));
    psi_max = std::max(psi_max, std::abs(psi0[n]));
    da = std::max(da, std::abs(a0[n] - a1[n]));
    dpsi = std::max(dpsi, std::abs(psi0[n] - psi1[n]));
  }
  std::printf("[ measured ] sides moved by L/2: max |a| = %.2e m/s^2, max diff %.2e; "
              "max |psi| = %.2e 1/s, max diff %.2e\n", a_max, da, psi_max, dpsi);
  ASSERT_GT(a_max, 0.1);
  // Round-off of pair sums in another order and of x - L: measured ~1e-14 relative.
  EXPECT_LT(da, 1e-11 * a_max);
  EXPECT_LT(dpsi, 1e-11 * psi_max);
}

// --- runs -----------------------------------------------------------------------------------

// A uniform lattice filling a doubly periodic box is an unbounded lattice: every particle must
// have the density of an interior particle of a large free lattice, and no force.
TEST(PeriodicSimulation, UniformLatticeHasTheInteriorDensityEverywhereAndNoForce) {
  const double dx = 0.5;
  integrate::SimulationConfig config;
  config.calibrate_masses = false;  // the images alone must make every particle interior
  config.periodic = periodic_box(true, 0.0, 10.0, true, -3.0, 3.0);
  const integrate::Simulation sim(lattice(2, 0.0, 20, -3.0, 12, dx, 1.0, 0.0, 0.0), config);
  // Reference: the centre particle of a free 40 x 40 lattice (no walls, no periodicity).
  integrate::SimulationConfig free_config;
  free_config.calibrate_masses = false;
  const integrate::Simulation big(lattice(2, -10.0, 40, -10.0, 40, dx, 1.0, 0.0, 0.0), free_config);
  double rho_ref = 0.0;
  const auto& q = big.particles();
  for (std::size_t i = 0; i < big.fluid_count(); ++i)
    if (std::abs(q.x[i] - 0.25) < 1e-9 && std::abs(q.y[i] - 0.25) < 1e-9) rho_ref = q.rho[i];
  ASSERT_GT(rho_ref, 0.0);
  const auto& p = sim.particles();
  ASSERT_EQ(sim.fluid_count(), 240u);
  double worst_rho = 0.0, worst_a = 0.0, worst_psi = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    worst_rho = std::max(worst_rho, std::abs(p.rho[i] / rho_ref - 1.0));
    worst_a = std::max({worst_a, std::abs(p.ax[i]), std::abs(p.ay[i])});
    worst_psi = std::max(worst_psi, std::abs(p.psi[i]));
  }
  std::printf("[ measured ] doubly periodic lattice: max |rho/rho_interior - 1| = %.2e, "
              "max |a| = %.2e m/s^2, max |psi| = %.2e 1/s\n", worst_rho, worst_a, worst_psi);
  EXPECT_LT(worst_rho, 1e-12);
  // The pair sum of each particle has ~40 terms of size m g / (rho Omega) |grad W| ~ 10 m/s^2
  // that cancel by the lattice's symmetry; their round-off is ~40 * 10 * 1e-16 = 4e-14 m/s^2
  // (measured 2e-15). 1e-12 leaves room for reordering and still fails for a single missing
  // or misplaced image (an edge particle without its images feels ~1 m/s^2).
  EXPECT_LT(worst_a, 1e-12);
  EXPECT_LT(worst_psi, 1e-12);  // at rest: no divergence at all
}

struct FlowResult {
  double max_depth_error = 0.0;  // m, max_i |d_i - d0| over all observations
  double max_velocity_error = 0.0;  // m/s, max_i |v_i - v0| over all observations
  double max_lattice_error = 0.0;   // m, max deviation from the rigidly translated lattice
  std::size_t min_count = 0, max_count = 0;
  bool mass_exact = true;
};

// Runs sim to t_end, observing every `every` seconds. The lattice moves rigidly: every
// particle's offset from the lattice nodes must equal that of (u t, v t).
FlowResult run_flow(integrate::Simulation& sim, double t_end, double every, double d0, double u0,
                    double v0, double dx, int dim) {
  FlowResult r;
  const double mass0 = sim.water_mass();
  r.min_count = r.max_count = sim.fluid_count();
  for (double t = every; t <= t_end + 1e-9; t += every) {
    sim.advance(t);
    const auto& p = sim.particles();
    r.min_count = std::min(r.min_count, sim.fluid_count());
    r.max_count = std::max(r.max_count, sim.fluid_count());
    // Every mass is the same number, so the sum is bit-identical whatever the order.
    r.mass_exact = r.mass_exact && sim.water_mass() == mass0;
    const auto offset = [dx](double c, double shift) {  // signed distance to the moved node
      const double o = std::remainder(c - 0.5 * dx - shift, dx);
      return std::abs(o);
    };
    for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
      r.max_depth_error = std::max(r.max_depth_error, std::abs(p.depth[i] - d0));
      r.max_velocity_error = std::max(
          {r.max_velocity_error, std::abs(p.u_full[i] - u0), std::abs(p.v_full[i] - v0)});
      r.max_lattice_error = std::max(r.max_lattice_error, offset(p.x[i], u0 * sim.time()));
      if (dim == 2)
        r.max_lattice_error = std::max(r.max_lattice_error, offset(p.y[i], v0 * sim.time()));
    }
  }
  return r;
}

// What a flow that should stay uniform may drift to with the default MUSCL stabilisation: a
// weakly unstable mode grows from round-off (1e-14) until the velocity jumps reach the MUSCL
// no-jump threshold of 1e-5 m/s (below it Pi_ij vanishes, formulation §2.4), where the
// Lax-Friedrichs dissipation holds it - the same mode as in the lake-at-rest validation, and
// it appears without any periodic side too. Measured in the 1-D case below: 1e-13 up to 10 s,
// saturated from 36 s on at max |u - 2| = 6.4e-6 m/s, max |d - 1| = 1.0e-6 m, lattice 2.5e-7
// m; in 2-D it saturates at 6.4e-6 m/s and 1.6e-6 m after ~110 s. Bounds: twice the threshold
// for v, 10x the saturated depth and 40x the lattice drift. A missing or wrong image near a
// periodic side gives O(0.1) m and m/s there from the first step.
constexpr double kMusclDriftVelocity = 2e-5;  // m/s
constexpr double kMusclDriftDepth = 1e-5;     // m
constexpr double kMusclDriftLattice = 1e-5;   // m

// u = 2 m/s, depth 1 m, flat frictionless bed, period 20 m: 5 crossings in 50 s.
FlowResult run_flow_1d(bool muscl, long& steps) {
  const double dx = 0.2, L = 20.0;
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.swe.muscl = muscl;
  config.calibrate_masses = false;
  config.periodic = periodic_box(true, 0.0, L, false, 0, 0);
  config.x_lo = 0.0;  // removal box = the periodic box: wrapping keeps everyone inside
  config.x_hi = L;
  integrate::Simulation sim(lattice(1, 0.0, 100, 0, 1, dx, 1.0, 2.0, 0.0), config);
  const FlowResult r = run_flow(sim, 50.0, 1.0, 1.0, 2.0, 0.0, dx, 1);
  EXPECT_EQ(sim.removals().count(), 0u);
  steps = sim.steps();
  return r;
}

TEST(PeriodicSimulation, UniformFlow1DCrossesManyPeriodsUnchanged) {
  long steps = 0;
  const FlowResult r = run_flow_1d(true, steps);
  std::printf("[ measured ] 1-D uniform flow, 5 periods, %ld steps: max |d - 1| = %.2e m, "
              "max |u - 2| = %.2e m/s, lattice %.2e m\n", steps, r.max_depth_error,
              r.max_velocity_error, r.max_lattice_error);
  EXPECT_TRUE(r.mass_exact);
  EXPECT_EQ(r.min_count, 100u);
  EXPECT_EQ(r.max_count, 100u);
  EXPECT_LT(r.max_depth_error, kMusclDriftDepth);
  EXPECT_LT(r.max_velocity_error, kMusclDriftVelocity);
  EXPECT_LT(r.max_lattice_error, kMusclDriftLattice);  // moved rigidly by u t = 100 m
}

// Without MUSCL (plain Lax-Friedrichs, dissipative at any jump) nothing grows: the periodic
// images are exact and only round-off of the positions (x + dt u, wrapped by L) remains.
TEST(PeriodicSimulation, UniformFlow1DWithoutMusclStaysAtRoundOff) {
  long steps = 0;
  const FlowResult r = run_flow_1d(false, steps);
  std::printf("[ measured ] 1-D uniform flow without MUSCL, %ld steps: max |d - 1| = %.2e m, "
              "max |u - 2| = %.2e m/s, lattice %.2e m\n", steps, r.max_depth_error,
              r.max_velocity_error, r.max_lattice_error);
  EXPECT_TRUE(r.mass_exact);
  EXPECT_EQ(r.min_count, 100u);
  EXPECT_EQ(r.max_count, 100u);
  // Measured 1.7e-13 m, 1.7e-13 m/s and 3.3e-13 m (round-off); 1e-11 is 30-60x that.
  EXPECT_LT(r.max_depth_error, 1e-11);
  EXPECT_LT(r.max_velocity_error, 1e-11);
  EXPECT_LT(r.max_lattice_error, 1e-11);
}

// (u, v) = (2, 1) m/s, depth 1 m, box 10 m x 6 m periodic in both: 4 crossings in x and 3.3 in
// y in 20 s.
TEST(PeriodicSimulation, UniformFlow2DCrossesManyPeriodsUnchanged) {
  const double dx = 0.5;
  integrate::SimulationConfig config;
  config.calibrate_masses = false;
  config.periodic = periodic_box(true, 0.0, 10.0, true, 0.0, 6.0);
  config.x_lo = config.y_lo = 0.0;
  config.x_hi = 10.0;
  config.y_hi = 6.0;
  integrate::Simulation sim(lattice(2, 0.0, 20, 0.0, 12, dx, 1.0, 2.0, 1.0), config);
  const FlowResult r = run_flow(sim, 20.0, 0.5, 1.0, 2.0, 1.0, dx, 2);
  std::printf("[ measured ] 2-D uniform flow, 20 s, %ld steps: max |d - 1| = %.2e m, "
              "max |v - (2, 1)| = %.2e m/s, lattice %.2e m\n", sim.steps(), r.max_depth_error,
              r.max_velocity_error, r.max_lattice_error);
  EXPECT_TRUE(r.mass_exact);
  EXPECT_EQ(sim.removals().count(), 0u);
  EXPECT_EQ(r.min_count, 240u);
  EXPECT_EQ(r.max_count, 240u);
  // Measured 7.2e-14 m, 3.2e-13 m/s, 2.3e-13 m: the MUSCL mode is still at round-off at 20 s.
  EXPECT_LT(r.max_depth_error, kMusclDriftDepth);
  EXPECT_LT(r.max_velocity_error, kMusclDriftVelocity);
  EXPECT_LT(r.max_lattice_error, kMusclDriftLattice);
}

// A channel periodic in x with mirror walls at y = 0 and y = 4 (the corners need the
// periodic-mirror images): the lattice is complete, so still water starts exactly flat and
// must stay at rest.
TEST(PeriodicSimulation, ChannelWithSideWallsKeepsALakeAtRest) {
  const double dx = 0.5;
  integrate::SimulationConfig config;
  config.calibrate_masses = false;
  config.periodic = periodic_box(true, 0.0, 10.0, false, 0, 0);
  config.walls.y_min = 0.0;
  config.walls.y_max = 4.0;
  integrate::Simulation sim(lattice(2, 0.0, 20, 0.0, 8, dx, 1.0, 0.0, 0.0), config);
  double d_initial = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i)
    d_initial = std::max(d_initial, std::abs(sim.particles().depth[i] - 1.0));
  const FlowResult r = run_flow(sim, 20.0, 1.0, 1.0, 0.0, 0.0, dx, 2);
  std::printf("[ measured ] periodic channel at rest, 20 s, %ld steps: initial max |d - 1| = "
              "%.2e m, max |d - 1| = %.2e m, max |v| = %.2e m/s\n", sim.steps(), d_initial,
              r.max_depth_error, r.max_velocity_error);
  EXPECT_LT(d_initial, 1e-12);  // a missing corner image would leave ~0.1 m there
  EXPECT_TRUE(r.mass_exact);
  EXPECT_EQ(r.min_count, 160u);
  EXPECT_EQ(r.max_count, 160u);
  // Measured 2.3e-14 m/s and 5.8e-14 m after 20 s (the MUSCL mode of the flows above starts
  // from there and would saturate at 6e-6 m/s after ~110 s): its bounds apply.
  EXPECT_LT(r.max_velocity_error, kMusclDriftVelocity);
  EXPECT_LT(r.max_depth_error, kMusclDriftDepth);
}

}  // namespace
