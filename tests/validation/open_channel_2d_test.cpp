// Validation (issue 5): uniform flow down the seed paper's inclined channel through an inflow and
// an outflow, with walls on both banks, and a tracer disc carried by it.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "record.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/dem.hpp"

namespace {

using namespace sphflood;

// The seed's channel: 1200 m x 400 m, bed slope 0.001 along x, depth 5 m, u = 2.9 m/s, Manning
// n = 0.0319 (formulation: u = d^(2/3) S^(1/2) / n gives 2.898 m/s), spacing 10 m. Inflow at
// x = 0 imposing the discharge per width q = d u, outflow at x = 1200 m holding d; walls at
// y = 0 and y = 400 m as MVBP polylines (the DEM banks of a real run).
constexpr double kL = 1200.0, kW = 400.0, kSlope = 0.001, kN = 0.0319, kDepth = 5.0;
const double kU = std::pow(kDepth, 2.0 / 3.0) * std::sqrt(kSlope) / kN;  // 2.8981 m/s

TEST(OpenChannel2D, UniformFlowStaysUniformAndCarriesADisc) {
  const auto start = std::chrono::steady_clock::now();
  const double dx = 10.0;
  terrain::Dem dem = terrain::Dem::from_function(static_cast<int>(kL / dx), static_cast<int>(kW / dx), dx,
                                                 [](double x, double) { return 10.0 - kSlope * x; });
  const terrain::BedParticles bed(dem, terrain::Roughness{kN, {}, "constant"});
  const terrain::BedSampler sampler(bed);
  const boundaries::VirtualWalls walls({boundaries::WallPolyline{{Vec2(-50, 0), Vec2(kL + 50, 0)}, false},
                                        boundaries::WallPolyline{{Vec2(kL + 50, kW), Vec2(-50, kW)}, false}},
                                       0.5 * dx);
  // A tracer disc of radius 50 m at (150, 200) m, D = 0.
  const Vec2 x0(150.0, 200.0);
  const double radius = 50.0;
  particles::FluidParticles f;
  const double s = kernels::lattice_sum<2>(1.2);
  for (double x = 0.5 * dx; x < kL; x += dx)
    for (double y = 0.5 * dx; y < kW; y += dx) {
      const double c = (Vec2(x, y) - x0).norm() <= radius ? 1.0 : 0.0;
      f.add(x, y, kWaterDensity * kDepth * dx * dx / s, kWaterDensity * kDepth, 1.2 * dx, c);
      f.u.back() = kU;
    }
  integrate::SimulationConfig config;
  config.calibrate_masses = false;
  config.virtual_walls = &walls;
  config.diffusivity.model = transport::DiffusivityModel::kNone;
  boundaries::OpenBoundary in;
  in.name = "inflow";
  in.start = Vec2(0.0, kW);  // the domain (x > 0) on the left of start -> end
  in.end = Vec2(0.0, 0.0);
  in.discharge = boundaries::TimeSeries::constant(kDepth * kU);
  in.discharge_unit = boundaries::DischargeUnit::kPerWidth;
  boundaries::OpenBoundary out;
  out.name = "outflow";
  out.kind = boundaries::OpenBoundaryKind::kOutflow;
  out.start = Vec2(kL, 0.0);
  out.end = Vec2(kL, kW);
  out.depth = boundaries::TimeSeries::constant(kDepth);
  config.open_boundaries = {in, out};
  config.open_boundary_spacing = dx;
  integrate::Simulation sim(std::move(f), config, &sampler);
  const double c_mass0 = sim.pollutant_mass();
  const double t_end = 300.0;
  sim.advance(t_end);

  // Depth and velocity away from the buffers (50 m from either end).
  const auto& p = sim.particles();
  double worst_d = 0.0, worst_u = 0.0, cx = 0.0, cy = 0.0, cm = 0.0;
  for (std::size_t i = 0; i < sim.fluid_count(); ++i) {
    if (p.x[i] > 50.0 && p.x[i] < kL - 50.0) {
      worst_d = std::max(worst_d, std::abs(p.depth[i] - kDepth) / kDepth);
      worst_u = std::max(worst_u, std::abs(std::hypot(p.u_full[i], p.v_full[i]) - kU) / kU);
    }
    const double m = p.mass[i] * p.conc[i];
    cx += m * p.x[i];
    cy += m * p.y[i];
    cm += m;
  }
  cx /= cm;
  cy /= cm;
  const Vec2 expected = x0 + Vec2(kU * t_end, 0.0);
  const double shift = (Vec2(cx, cy) - expected).norm();
  const double balance = sim.pollutant_balance().relative_residual();
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("[ measured ] 2-D channel at %.0f s: max |d - d0|/d0 %.2e, max ||v| - u0|/u0 %.2e, disc centroid "
              "(%.2f, %.2f) vs (%.2f, %.2f), off by %.2f m; pollutant %.6g of %.6g kg, balance %.1e\n",
              t_end, worst_d, worst_u, cx, cy, expected.x(), expected.y(), shift, cm / kWaterDensity, c_mass0,
              balance);
  validation::record("open_channel_2d_uniform", 2, dx, sim.fluid_count(), sim.steps(), wall_s,
                     "max_rel_depth=" + validation::fmt("%.2e", worst_d) + " max_rel_velocity=" +
                         validation::fmt("%.2e", worst_u) + " disc_offset_m=" + validation::fmt("%.2f", shift),
                     "<= 1e-2 (issue 5); disc within one spacing (10 m)");
  EXPECT_LT(worst_d, 0.01);  // the 1 %
  EXPECT_LT(worst_u, 0.01);
  EXPECT_LT(shift, dx);  // the disc translates to x0 + u t within one spacing
  EXPECT_LT(std::abs(balance), 1e-10);
}

}  // namespace
