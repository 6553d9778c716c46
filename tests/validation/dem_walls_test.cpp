// Validation: the DEM's outer edge and its nodata cells act as walls (MVBP along traced faces).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "record.hpp"
#include "sphflood/boundaries/dem_walls.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"

namespace {

using namespace sphflood;

TEST(DemWalls, DamBreakStaysInsideValidCells) {
  // 40 x 30 cells of 1 m, flat bed, a 6 x 4 nodata block (a building) in the middle; 2 m of
  // water in the left third, 0.5 m elsewhere; fluid particles at 0.5 m.
  terrain::Dem dem = terrain::Dem::from_function(40, 30, 1.0, [](double, double) { return 0.0; });
  for (int row = 13; row < 17; ++row)
    for (int col = 20; col < 26; ++col) dem.valid[dem.index(col, row)] = 0;
  const terrain::BedParticles bed(dem, terrain::Roughness{0.03, {}, "constant"});
  const terrain::BedSampler sampler(bed);
  const double dx = 0.5;
  const boundaries::VirtualWalls walls(boundaries::dem_wall_polylines(dem), 0.5 * dx);
  const auto valid_at = [&](double x, double y) {
    const Vec2 pix = dem.geo.pixel_of_local(Vec2(x, y));
    const int c = static_cast<int>(std::floor(pix.x())), r = static_cast<int>(std::floor(pix.y()));
    return c >= 0 && r >= 0 && c < dem.width() && r < dem.height() && dem.valid[dem.index(c, r)];
  };
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<2>(1.2);
  for (double x = 0.5 * dx; x < 40.0; x += dx)
    for (double y = 0.5 * dx; y < 30.0; y += dx) {
      if (!valid_at(x, y)) continue;
      const double d = x < 13.0 ? 2.0 : 0.5;
      f.add(x, y, kWaterDensity * d * dx * dx / s, kWaterDensity * d, 1.2 * dx);
    }
  const std::size_t n0 = f.size();
  integrate::SimulationConfig config;
  config.virtual_walls = &walls;
  config.calibrate_masses = false;
  const auto start = std::chrono::steady_clock::now();
  integrate::Simulation sim(std::move(f), config, &sampler);
  const double mass0 = sim.water_mass();
  sim.advance(10.0);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::size_t outside = 0;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i)
    if (!valid_at(p.x[i], p.y[i])) ++outside;
  std::printf("DEM walls dam break (40 x 30 m, building 6 x 4 m, 10 s): %zu of %zu particles outside valid cells, %zu removed, %ld steps, %.1f s\n",
              outside, sim.fluid_count(), sim.removals().count(), sim.steps(), wall_s);
  validation::record("dam break around a nodata building, DEM edge and hole as walls, 10 s", 2, dx,
                     sim.fluid_count(), sim.steps(), wall_s,
                     std::to_string(outside) + " particles outside valid cells, " +
                         std::to_string(sim.removals().count()) + " removed",
                     "none outside, none removed");
  EXPECT_EQ(outside, 0u);
  EXPECT_EQ(sim.fluid_count(), n0);
  EXPECT_NEAR(sim.water_mass(), mass0, 1e-12 * mass0);
}

}  // namespace
