// Walls: the DEM's outer edge and nodata cells as walls (MVBP along traced faces), and walls
// along an oblique polyline holding water at rest and containing a dam break.
#include <algorithm>
#include <cmath>

#include "case_support.hpp"
#include "sphflood/boundaries/dem_walls.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"

namespace sphflood::verify::detail {
namespace {

// 40 x 30 cells of 1 m, flat bed, a 6 x 4 nodata block (a building) in the middle; 2 m of
// water in the left third, 0.5 m elsewhere; fluid particles at dx; 10 s.
CaseRecord dem_walls(double dx) {
  const Stopwatch clock;
  terrain::Dem dem = terrain::Dem::from_function(40, 30, 1.0, [](double, double) { return 0.0; });
  for (int row = 13; row < 17; ++row)
    for (int col = 20; col < 26; ++col) dem.valid[dem.index(col, row)] = 0;
  const terrain::BedParticles bed(dem, terrain::Roughness{0.03, {}, "constant"});
  const terrain::BedSampler sampler(bed);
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
  integrate::Simulation sim(std::move(f), config, &sampler);
  const double mass0 = sim.water_mass();
  sim.advance(10.0);
  std::size_t outside = 0;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i)
    if (!valid_at(p.x[i], p.y[i])) ++outside;
  CaseRecord rec = make_record("dem-walls-2d", 2, "none (containment counts in the metrics)", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  rec.mass_error = std::abs(sim.water_mass() - mass0) / mass0;
  rec.metrics = {{"outside_valid_cells", static_cast<double>(outside)},
                 {"removed", static_cast<double>(sim.removals().count())},
                 {"particles_initial", static_cast<double>(n0)}};
  rec.wall_s = clock.seconds();
  Checks c(rec);
  c.equal("particles outside valid cells", static_cast<double>(outside), 0.0);
  c.equal("particles lost", static_cast<double>(n0 - sim.fluid_count()), 0.0);
  c.at_most("water mass change", rec.mass_error, 1e-12);
  c.finish();
  return rec;
}

// A square basin of side 20 m rotated by 30 degrees about the origin.
std::vector<Vec2> basin() {
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  std::vector<Vec2> corners;
  for (Vec2 p : {Vec2(-10, -10), Vec2(10, -10), Vec2(10, 10), Vec2(-10, 10)})
    corners.emplace_back(c * p.x() - s * p.y(), s * p.x() + c * p.y());
  return corners;  // counter-clockwise: the fluid is inside (to the left)
}

bool inside_basin(const Vec2& p) {
  const double c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  const Vec2 q(c * p.x() + s * p.y(), -s * p.x() + c * p.y());
  return std::abs(q.x()) < 10.0 && std::abs(q.y()) < 10.0;
}

// Still water 1 m deep, or a dam break 2 | 0.5 m across the basin's middle, for 10 s.
CaseRecord basin_case(bool dam_break, double dx) {
  const Stopwatch clock;
  const double t_end = 10.0, c = std::cos(kPi / 6), s = std::sin(kPi / 6);
  const boundaries::VirtualWalls walls({boundaries::WallPolyline{basin(), true}}, 0.5 * dx);
  particles::FluidParticles f;
  const double ls = kernels::lattice_sum<2>(1.2);
  // The fluid lattice is aligned with the basin, half a spacing from its walls.
  for (double a = -10 + 0.5 * dx; a < 10; a += dx)
    for (double b = -10 + 0.5 * dx; b < 10; b += dx) {
      const double d = dam_break ? (a < 0 ? 2.0 : 0.5) : 1.0;
      f.add(c * a - s * b, s * a + c * b, kWaterDensity * d * dx * dx / ls, kWaterDensity * d, 1.2 * dx);
    }
  const std::size_t n0 = f.size();
  integrate::SimulationConfig config;
  config.virtual_walls = &walls;
  config.calibrate_masses = false;
  integrate::Simulation sim(std::move(f), config);
  const double mass0 = sim.water_mass();
  sim.advance(t_end);
  double max_u = 0.0;
  std::size_t outside = 0;
  const auto& p = sim.particles();
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    max_u = std::max(max_u, std::hypot(p.u_full[i], p.v_full[i]));
    if (!inside_basin(Vec2(p.x[i], p.y[i]))) ++outside;
  }
  CaseRecord rec = make_record(dam_break ? "basin-dam-break-2d" : "basin-at-rest-2d", 2,
                               "none (containment and speed in the metrics)", dx);
  rec.particles = sim.fluid_count();
  rec.steps = sim.steps();
  rec.mass_error = std::abs(sim.water_mass() - mass0) / mass0;
  rec.metrics = {{"max_u", max_u}, {"outside", static_cast<double>(outside)},
                 {"particles_initial", static_cast<double>(n0)}};
  rec.wall_s = clock.seconds();
  Checks ck(rec);
  ck.equal("particles outside the basin", static_cast<double>(outside), 0.0);
  ck.equal("particles lost", static_cast<double>(n0 - sim.fluid_count()), 0.0);
  ck.at_most("water mass change", rec.mass_error, 1e-12);
  // At rest: measured max|u| 2.6e-2 m/s at 0.5 m (the staircase of the rotated walls' wall
  // particles stirs the corners); 0.05 bounds that, for 0.5 m and finer.
  if (!dam_break && dx <= 0.5) ck.below("max|u| (m/s)", max_u, 0.05);
  ck.finish();
  return rec;
}

}  // namespace

void add_wall_cases(std::vector<CaseInfo>& out) {
  out.push_back({"dem-walls-2d", "dam break around a nodata building, DEM edge and hole as walls, 10 s", 2,
                 {2.0, 1.0, 0.5}, 2, false, dem_walls});
  out.push_back({"basin-at-rest-2d", "still water in a basin rotated 30 deg (MVBP walls), 10 s", 2, {2.0, 1.0, 0.5}, 2,
                 false, [](double dx) { return basin_case(false, dx); }});
  out.push_back({"basin-dam-break-2d", "dam break 2|0.5 m in the rotated basin (MVBP walls), 10 s", 2,
                 {2.0, 1.0, 0.5}, 2, false, [](double dx) { return basin_case(true, dx); }});
}

}  // namespace sphflood::verify::detail
