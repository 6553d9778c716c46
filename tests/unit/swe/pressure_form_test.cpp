// The blended pressure form: its Froude weight, and its acceleration against the balanced and
// the variational forms on one 1-D water body with a shore on one side and a dam face on the
// other.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sphflood/integrate/simulation.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/terrain/bed_line.hpp"

namespace {

using namespace sphflood;

TEST(BlendWeight, ZeroInSlowWaterOneInFastWaterMonotoneBetween) {
  const double full = 0.2;
  EXPECT_EQ(swe::blend_weight(0.0, full), 0.0);
  EXPECT_EQ(swe::blend_weight(0.25 * full, full), 0.0);  // exactly the balanced form up to Fr_full / 4
  EXPECT_EQ(swe::blend_weight(full, full), 1.0);
  EXPECT_EQ(swe::blend_weight(5.0, full), 1.0);
  EXPECT_NEAR(swe::blend_weight(0.625 * full, full), 0.5, 1e-12);  // smoothstep midpoint
  double last = 0.0;
  for (double fr = 0.0; fr <= 1.2 * full; fr += 0.001) {
    const double w = swe::blend_weight(fr, full);
    EXPECT_GE(w, last);
    last = w;
  }
}

// Bed: a bank rising above the surface (eta 1 m) on the left, a flat floor at 0 on the right.
// Water from the shore to x = 12 m, where a removed dam leaves a free face over the floor.
struct Scene1d {
  std::vector<double> bed;
  terrain::BedLine line;
  static constexpr double kDx = 0.1, kEta = 1.0, kFace = 12.0;
  static double elevation(double x) { return x < 5.0 ? 0.4 * (5.0 - x) : 0.0; }
  Scene1d() : bed(make_bed()), line(0.5 * kDx, kDx, bed, {0.0}) {}
  static std::vector<double> make_bed() {
    std::vector<double> b;
    for (double x = 0.5 * kDx; x < 20.0; x += kDx) b.push_back(elevation(x));
    return b;
  }
};

// Accelerations of the initial state (velocity u everywhere) with the given form.
std::vector<double> accelerations(const Scene1d& s, swe::PressureForm form, double u, std::vector<double>* x = nullptr) {
  particles::FluidParticles f;
  const double kappa = 1.2, ls = kernels::lattice_sum<1>(kappa);
  for (double xp = 0.5 * Scene1d::kDx; xp < Scene1d::kFace; xp += Scene1d::kDx) {
    const double d0 = Scene1d::kEta - s.line.sample(xp).elevation;
    if (d0 <= 1e-3) continue;
    f.add(xp, 0.0, kWaterDensity * d0 * Scene1d::kDx / ls, kWaterDensity * d0, kappa * Scene1d::kDx);
    f.u.back() = u;
  }
  integrate::SimulationConfig config;
  config.swe.dim = 1;
  config.swe.pressure = form;
  config.walls.x_min = 0.0;
  config.walls.x_max = 20.0;
  const integrate::Simulation sim(std::move(f), config, nullptr, &s.line);
  const auto& p = sim.particles();
  std::vector<double> a(p.ax.begin(), p.ax.begin() + static_cast<std::ptrdiff_t>(sim.fluid_count()));
  if (x) x->assign(p.x.begin(), p.x.begin() + static_cast<std::ptrdiff_t>(sim.fluid_count()));
  return a;
}

TEST(BlendedPressure, StillWaterIsTheBalancedFormExceptAtTheSpillingFace) {
  const Scene1d s;
  std::vector<double> x;
  const auto blended = accelerations(s, swe::PressureForm::kBlended, 0.0, &x);
  const auto balanced = accelerations(s, swe::PressureForm::kBalanced, 0.0);
  const auto variational = accelerations(s, swe::PressureForm::kVariational, 0.0);
  ASSERT_EQ(blended.size(), balanced.size());
  ASSERT_GT(blended.size(), 50u);
  std::size_t face = 0, shore = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] > x[face]) face = i;
    if (x[i] < x[shore]) shore = i;
  }
  // Away from the face (more than 2 h0 = 0.24 m), bit for bit the balanced form: the lake's
  // shore on the bank included.
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (x[i] < Scene1d::kFace - 0.3) {
      EXPECT_EQ(blended[i], balanced[i]) << "x = " << x[i];
    }
  }
  EXPECT_EQ(blended[shore], balanced[shore]);
  // The last particle at the face is an edge whose support reaches over the floor: the
  // variational form's push. The balanced form's is much weaker there (the surface is flat up
  // to the last particle), which is what held a dam face back.
  EXPECT_EQ(blended[face], variational[face]);
  EXPECT_GT(blended[face], 2.0 * std::abs(balanced[face]));
  EXPECT_GT(blended[face], 0.0);  // outwards, over the floor
}

TEST(BlendedPressure, FastWaterIsTheVariationalForm) {
  const Scene1d s;
  // u = 4 m/s over at most 1 m of water: Fr >= 1.28 > Fr_full = 1 at every particle.
  const auto blended = accelerations(s, swe::PressureForm::kBlended, 4.0);
  const auto variational = accelerations(s, swe::PressureForm::kVariational, 4.0);
  const auto balanced = accelerations(s, swe::PressureForm::kBalanced, 4.0);
  ASSERT_EQ(blended.size(), variational.size());
  double differs = 0.0;
  for (std::size_t i = 0; i < blended.size(); ++i) {
    EXPECT_EQ(blended[i], variational[i]) << "particle " << i;
    differs = std::max(differs, std::abs(variational[i] - balanced[i]));
  }
  EXPECT_GT(differs, 1e-3);  // the two forms do differ on this bed, so the test can tell them apart
}

}  // namespace

// A particle with no neighbour (spray thrown off a front, the last of a drained pool) gives the
// balanced form's difference gradient nothing to difference: without a fallback it feels no bed
// slope and coasts over the terrain, uphill too, with the depth of its own kernel. The blended
// form gives it the variational acceleration: down the bed slope, -g b' (the bed source of the
// classical depth-averaged equations; no pair force, no friction at rest).
TEST(BlendedPressure, ParticleAloneSlidesDownTheBedSlope) {
  const double dx = 1.0, slope = 0.25;
  std::vector<double> bed;
  for (double x = 0.5 * dx; x < 200.0; x += dx) bed.push_back(slope * x);
  const terrain::BedLine line(0.5 * dx, dx, bed, {0.0});
  for (const auto form : {swe::PressureForm::kBlended, swe::PressureForm::kVariational}) {
    particles::FluidParticles f;
    f.add(100.0, 0.0, kWaterDensity * 0.5 * dx, kWaterDensity * 0.5, 1.2 * dx);
    integrate::SimulationConfig config;
    config.swe.dim = 1;
    config.swe.pressure = form;
    config.walls.x_min = 0.0;
    config.walls.x_max = 200.0;
    const integrate::Simulation sim(std::move(f), config, nullptr, &line);
    // The bed's MLS fit of a plane is the plane: b' = slope to round-off.
    EXPECT_NEAR(sim.particles().ax[0], -kGravity * slope, 1e-9);
  }
}
