// Particle seeding: counts, lattice-sum masses, volume against the grid within a derived bound, level depths.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/setup/initial_water.hpp"
#include "sphflood/setup/seeding.hpp"
#include "support/basins.hpp"
#include "support/input_errors.hpp"

namespace {

using namespace sphflood;
using setup::DepthSampling;
using setup::WaterGrid;
using sphflood::testing::basin_dem;
using sphflood::testing::input_error_of;

double plane(double x, double y) { return 90.0 + 0.05 * x + 0.03 * y; }

// A bound on |sum_p d_p s^2 - sum_c d_c A| for cell sampling on an axis-aligned lattice.
// The lattice is separable: DEM column c holds n_x(c) lattice columns and row r n_y(r)
// lattice rows, with n_x(c) s = dx + a_c and n_y(r) s = dy + b_r. Writing
// e(x) = s #{lattice x-coordinates in [0, x)} - x, the centred lattice gives |e| <= s/2 and
// e(0) = 0, and a_c = e(x_{c+1}) - e(x_c); |b_r| <= s. Then
//   sum_p d_p s^2 - sum_c d_c dx dy = sum_{c,r} d_cr (a_c dy + b_r dx + a_c b_r),
// and summation by parts along each DEM row gives |sum_c d_cr a_c| <= (s/2) TV_r with
// TV_r = sum_{c >= 1} |d_c - d_{c-1}| + |d_last| (the jump into the first cell has e(0) = 0).
// With the same along each column:
//   |error| <= (s/2) [ (dy + s) sum_r TV_r + dx sum_c TV_c ].
// So the error lives only where the depth jumps (shores, raster edges, the staircase of a
// sloping bed), and it is 0 when s divides the cell size (every e(x_c) = 0).
double lattice_volume_bound(const terrain::Dem& dem, const WaterGrid& w, double s) {
  const double dx = dem.geo.pixel_width(), dy = dem.geo.pixel_height();
  // Lattice rows run from the south; DEM rows from the north: walk rows south to north.
  const auto d = [&](int col, int j) { return w.depth[dem.index(col, dem.height() - 1 - j)]; };
  double tv_rows = 0.0, tv_cols = 0.0;
  for (int j = 0; j < dem.height(); ++j) {
    for (int c = 1; c < dem.width(); ++c) tv_rows += std::abs(d(c, j) - d(c - 1, j));
    tv_rows += std::abs(d(dem.width() - 1, j));
  }
  for (int c = 0; c < dem.width(); ++c) {
    for (int j = 1; j < dem.height(); ++j) tv_cols += std::abs(d(c, j) - d(c, j - 1));
    tv_cols += std::abs(d(c, dem.height() - 1));
  }
  return 0.5 * s * ((dy + s) * tv_rows + dx * tv_cols);
}

TEST(Seeding, OneParticlePerWetCellAtTheDemSpacing) {
  const terrain::Dem dem = basin_dem();
  const WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), std::nullopt);
  setup::SeedReport r;
  const auto f = setup::seed_particles(w, dem, 10.0, 1.2, 1e-3, DepthSampling::kCell, &r);
  ASSERT_EQ(f.size(), 600u);
  EXPECT_EQ(r.count, 600u);
  EXPECT_EQ(r.sampling, DepthSampling::kCell);
  const double s = kernels::lattice_sum<2>(1.2);
  EXPECT_DOUBLE_EQ(r.lattice_sum, s);
  for (std::size_t i = 0; i < f.size(); ++i) {
    // Particles sit on the cell centres, (i + 1/2) 10 m.
    EXPECT_DOUBLE_EQ(std::fmod(f.x[i], 10.0), 5.0);
    EXPECT_DOUBLE_EQ(std::fmod(f.y[i], 10.0), 5.0);
    EXPECT_DOUBLE_EQ(f.rho0[i], kWaterDensity * 10.0);
    EXPECT_DOUBLE_EQ(f.mass[i], kWaterDensity * 10.0 * 100.0 / s);
    EXPECT_DOUBLE_EQ(f.h0[i], 12.0);
    EXPECT_EQ(f.u[i], 0.0);
  }
  EXPECT_NEAR(r.lattice_volume_m3, w.volume(), 1e-9 * w.volume());
  EXPECT_NEAR(r.particle_volume_m3, w.volume() / s, 1e-9 * w.volume());
  EXPECT_DOUBLE_EQ(r.grid_volume_m3, 600000.0);
}

TEST(Seeding, SummationDepthOfTheLatticeIsTheCellDepth) {
  // rho_i = sum_j m_j W(r_ij, h): with m = rho_w d s^2 / S and h = kappa s an interior particle
  // of a uniform lake has exactly rho_w d.
  const terrain::Dem dem = basin_dem();
  const WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), std::nullopt);
  for (double kappa : {1.2, 1.5}) {
    const auto f = setup::seed_particles(w, dem, 5.0, kappa);
    std::size_t centre = 0;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (std::hypot(f.x[i] - 200, f.y[i] - 150) < std::hypot(f.x[centre] - 200, f.y[centre] - 150))
        centre = i;
    double rho = 0.0;
    for (std::size_t j = 0; j < f.size(); ++j)
      rho += f.mass[j] * kernels::CubicSpline2D::value(
                             std::hypot(f.x[centre] - f.x[j], f.y[centre] - f.y[j]), f.h0[centre]);
    EXPECT_NEAR(rho / kWaterDensity, 10.0, 1e-12) << kappa;
  }
}

TEST(Seeding, FinerAndCoarserSpacingsCountAndVolume) {
  const terrain::Dem dem = basin_dem();
  const WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), std::nullopt);
  setup::SeedReport r;
  // Spacing dividing the cells: exactly (10 / s)^2 particles per wet cell and the grid volume.
  for (double s : {5.0, 2.5, 2.0}) {
    const auto f = setup::seed_particles(w, dem, s, 1.2, 1e-3, DepthSampling::kCell, &r);
    const double per_cell = (10.0 / s) * (10.0 / s);
    EXPECT_EQ(static_cast<double>(f.size()), 600.0 * per_cell) << s;
    EXPECT_NEAR(r.lattice_volume_m3, w.volume(), 1e-9 * w.volume()) << s;
  }
  // 25 m > 10 m cells: lattice x = 12.5 + 25 i in the basin (50, 350): 62.5 .. 337.5, 12 of
  // them; y: 62.5 .. 237.5, 8 of them.
  const auto coarse = setup::seed_particles(w, dem, 25.0, 1.2, 1e-3, DepthSampling::kCell, &r);
  EXPECT_EQ(coarse.size(), 96u);
  EXPECT_NEAR(r.lattice_volume_m3, 96 * 625.0 * 10.0, 1e-6);
}

TEST(Seeding, VolumeWithinTheLatticeCountingBound) {
  // A sloping lake in a corner of a planar DEM (depth 0..10 m with a staircase of cell depths)
  // and the flat basin (uniform depth, sharp shores), at spacings that do not divide the cell.
  const terrain::Dem sloping = terrain::Dem::from_function(40, 30, 10.0, plane);
  const terrain::Dem flat = basin_dem();
  const WaterGrid ws = setup::fill_from_seed(sloping, 100.0, Vec2(5, 5), std::nullopt);
  const WaterGrid wf = setup::fill_from_seed(flat, 100.0, Vec2(105, 105), std::nullopt);
  for (const auto* pair : {&sloping, &flat}) {
    const terrain::Dem& dem = *pair;
    const WaterGrid& w = pair == &sloping ? ws : wf;
    for (double s : {3.7, 7.0, 13.0, 10.0 / 3.0}) {
      setup::SeedReport r;
      setup::seed_particles(w, dem, s, 1.2, 0.0, DepthSampling::kCell, &r);
      const double bound = lattice_volume_bound(dem, w, s);
      const double error = std::abs(r.lattice_volume_m3 - w.volume());
      std::printf("[ measure  ] %s s = %.4g m: |V_lattice - V_grid| / V_grid = %.3e, bound %.3e\n",
                  pair == &sloping ? "sloping" : "flat", s, error / w.volume(), bound / w.volume());
      EXPECT_LE(error, bound * (1.0 + 1e-12) + 1e-9 * w.volume()) << s;
      // The bound says something (it grows like s / lake size: 27 % at 13 m on the sloping lake).
      if (s < 10.0) {
        EXPECT_LT(bound, 0.12 * w.volume()) << s;
      }
      EXPECT_NEAR(r.particle_volume_m3, r.lattice_volume_m3 / r.lattice_sum, 1e-9 * w.volume());
    }
  }
}

TEST(Seeding, LevelSamplingGivesLevelMinusBedOnASlopingLake) {
  const terrain::Dem dem = terrain::Dem::from_function(40, 30, 10.0, plane);
  const WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(5, 5), std::nullopt);
  setup::SeedReport r;
  const double spacing = 3.7;
  const auto f = setup::seed_particles(w, dem, spacing, 1.2, 1e-3, DepthSampling::kAuto, &r);
  EXPECT_EQ(r.sampling, DepthSampling::kLevel);  // a level fill carries its level
  ASSERT_GT(f.size(), 1000u);
  std::size_t checked = 0;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const double d = f.rho0[i] / kWaterDensity;
    EXPECT_GE(d, 1e-3);
    EXPECT_DOUBLE_EQ(f.mass[i], f.rho0[i] * spacing * spacing / r.lattice_sum);
    // The particle's cell is wet (seeding never leaves the fill).
    const Vec2 p = dem.geo.pixel_of_local(Vec2(f.x[i], f.y[i]));
    EXPECT_GT(w.depth[dem.index(static_cast<int>(p.x()), static_cast<int>(p.y()))], 0.0);
    // Bilinear reproduces the plane between the outer cell centres (5 m from the edges).
    if (f.x[i] >= 5.0 && f.y[i] >= 5.0 && f.x[i] <= 395.0 && f.y[i] <= 295.0) {
      EXPECT_NEAR(d, 100.0 - plane(f.x[i], f.y[i]), 1e-11) << f.x[i] << ", " << f.y[i];
      ++checked;
    }
  }
  EXPECT_GT(checked, f.size() * 4 / 5);  // all but the strips along the edges
  // Cell sampling on the same lake is a staircase: up to (0.05 + 0.03) x 5 m off.
  const auto g = setup::seed_particles(w, dem, spacing, 1.2, 1e-3, DepthSampling::kCell);
  double worst = 0.0;
  for (std::size_t i = 0; i < g.size(); ++i)
    worst = std::max(worst, std::abs(g.rho0[i] / kWaterDensity - (100.0 - plane(g.x[i], g.y[i]))));
  EXPECT_GT(worst, 0.2);
  EXPECT_LE(worst, 0.4 + 1e-9);
}

TEST(Seeding, BilinearBedIsExactForPlanesAndKeepsOwnCellBesideNodata) {
  terrain::Dem dem = terrain::Dem::from_function(6, 5, 2.0, plane);
  EXPECT_NEAR(setup::bilinear_bed(dem, Vec2(3.3, 4.1)), plane(3.3, 4.1), 1e-12);
  EXPECT_NEAR(setup::bilinear_bed(dem, Vec2(1.0, 1.0)), plane(1.0, 1.0), 1e-12);  // a centre
  EXPECT_NEAR(setup::bilinear_bed(dem, Vec2(0.2, 5.0)), plane(1.0, 5.0), 1e-12);  // clamped in x
  dem.valid[dem.index(2, 2)] = 0;  // centre (5, 5), cell x 4..6, y 4..6
  // (3.5, 3.5) lies in cell (col 1, row 3) and its four surrounding centres include (5, 5):
  // its own cell's elevation, not an interpolation towards a meaningless value.
  EXPECT_DOUBLE_EQ(setup::bilinear_bed(dem, Vec2(3.5, 3.5)), dem.elevation[dem.index(1, 3)]);
}

TEST(Seeding, ShallowPointsAreSkippedAndCounted) {
  terrain::Dem dem = basin_dem();
  WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), std::nullopt);
  w.depth[dem.index(10, 10)] = 5e-4;  // below the 1 mm default
  w.level.reset();                    // a depth grid, not a level fill
  setup::SeedReport r;
  const auto f = setup::seed_particles(w, dem, 5.0, 1.2, 1e-3, DepthSampling::kAuto, &r);
  EXPECT_EQ(r.sampling, DepthSampling::kCell);
  EXPECT_EQ(r.shallow_skipped, 4u);
  EXPECT_EQ(f.size(), 600u * 4u - 4u);
}

TEST(Seeding, NodataCellsGetNoParticlesAndClearNodataDropsTheirWater) {
  terrain::Dem dem = basin_dem();
  WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), std::nullopt);
  w.level.reset();
  dem.valid[dem.index(12, 12)] = 0;  // a hole appears under the water
  const auto f = setup::seed_particles(w, dem, 10.0);
  EXPECT_EQ(f.size(), 599u);
  EXPECT_EQ(setup::clear_nodata_cells(w, dem), 1u);
  EXPECT_EQ(w.depth[dem.index(12, 12)], 0.0);
  EXPECT_EQ(w.wet_cells(), 599u);
}

TEST(Seeding, SmallLakeOnALargeDemVisitsOnlyItsBox) {
  // 3000 x 3000 cells of 1 m with one 20 x 20 m pit: seeding at 0.25 m looks at the pit's
  // lattice points, not the raster's 1.44e8 (timing printed, not asserted: the machine is
  // shared). Exactly the particles the pit geometry says.
  const terrain::Dem dem = terrain::Dem::from_function(3000, 3000, 1.0, [](double x, double y) {
    return (x > 1500 && x < 1520 && y > 700 && y < 720) ? 0.0 : 5.0;
  });
  const WaterGrid w = setup::fill_from_seed(dem, 2.0, Vec2(1510, 710), std::nullopt);
  const auto t0 = std::chrono::steady_clock::now();
  setup::SeedReport r;
  const auto f = setup::seed_particles(w, dem, 0.25, 1.2, 1e-3, DepthSampling::kCell, &r);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[ measure  ] seeding 6400 particles on a 9e6-cell DEM: %.3f s\n", seconds);
  EXPECT_EQ(f.size(), 80u * 80u);
  EXPECT_NEAR(r.lattice_volume_m3, 400 * 2.0, 1e-9);
}

TEST(Seeding, Errors) {
  const terrain::Dem dem = basin_dem();
  WaterGrid w = setup::fill_from_seed(dem, 100.0, Vec2(105, 105), std::nullopt);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(input_error_of([&] { setup::seed_particles(w, dem, 0.0); }).find("spacing"), std::string::npos);
  EXPECT_NE(input_error_of([&] { setup::seed_particles(w, dem, nan); }).find("spacing"), std::string::npos);
  EXPECT_NE(input_error_of([&] { setup::seed_particles(w, dem, 5.0, 0.0); }).find("kappa"), std::string::npos);
  EXPECT_NE(input_error_of([&] { setup::seed_particles(w, dem, 5.0, 1.2, -1.0); }).find(">= 0"),
            std::string::npos);
  EXPECT_NE(input_error_of([&] { setup::seed_particles(w, dem, 5.0, 1.2, 20.0); }).find("no particle"),
            std::string::npos);
  WaterGrid small = w;
  small.width = 39;
  EXPECT_NE(input_error_of([&] { setup::seed_particles(small, dem, 5.0); }).find("not on the DEM grid"),
            std::string::npos);
  EXPECT_NE(input_error_of([&] { setup::clear_nodata_cells(small, dem); }).find("not on the grid"),
            std::string::npos);
  w.level.reset();
  EXPECT_NE(input_error_of([&] {
              setup::seed_particles(w, dem, 5.0, 1.2, 1e-3, DepthSampling::kLevel);
            }).find("needs a level fill"),
            std::string::npos);
}

}  // namespace
