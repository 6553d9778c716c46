// Manning friction by backward Euler: the closed-form factor, and one particle's kick and drift.
#include <gtest/gtest.h>

#include <cmath>

#include "sphflood/core/types.hpp"
#include "sphflood/integrate/leapfrog.hpp"
#include "sphflood/integrate/manning_friction.hpp"

namespace {

using namespace sphflood;

// The factor solves the implicit update v = v* - tau c |v| v exactly, lies in (0, 1] and is 1
// without friction.
TEST(ManningFriction, FactorSolvesTheBackwardEulerUpdate) {
  for (const double c : {1e-4, 0.05, 3.0})
    for (const double tau : {1e-3, 0.1, 10.0})
      for (const double speed : {0.0, 0.01, 2.0, 40.0}) {
        const double k = integrate::implicit_friction_factor(c, tau, speed);
        const double v = k * speed;
        EXPECT_GT(k, 0.0);
        EXPECT_LE(k, 1.0);
        EXPECT_NEAR(v + tau * c * v * v, speed, 1e-13 * (1.0 + speed)) << c << " " << tau << " " << speed;
      }
  double u = 1.5, v = -0.5;
  integrate::apply_implicit_friction(0.0, 1.0, u, v);
  EXPECT_EQ(u, 1.5);
  EXPECT_EQ(v, -0.5);
}

TEST(ManningFriction, CoefficientIsGravityTimesNSquaredOverDepthToFourThirds) {
  EXPECT_DOUBLE_EQ(integrate::manning_coefficient(0.03, 2.0, 1e-3), kGravity * 0.03 * 0.03 / std::pow(2.0, 4.0 / 3.0));
  EXPECT_DOUBLE_EQ(integrate::manning_coefficient(0.03, 1e-6, 1e-3), kGravity * 0.03 * 0.03 / std::pow(1e-3, 4.0 / 3.0));
  EXPECT_EQ(integrate::manning_coefficient(0.0, 2.0, 1e-3), 0.0);
}

// One particle: v^(n+1/2) = (v^(n-1/2) + a kick) k(kick), v^(n+1) = (v^(n+1/2) + a dt/2) k(dt/2),
// x^(n+1) = x^n + dt v^(n+1/2), with k the closed-form factor of each velocity's own interval.
TEST(ManningFriction, OneParticleKickAndDriftMatchTheClosedForm) {
  particles::FluidParticles f;
  f.add(10.0, 20.0, 1.0, kWaterDensity * 0.5, 1.0);
  f.u[0] = 1.2, f.v[0] = -0.4, f.ax[0] = 0.3, f.ay[0] = 0.6, f.depth[0] = 0.5, f.manning[0] = 0.035;
  const double dt = 0.4, dt_prev = 0.3, kick = 0.5 * (dt + dt_prev);
  const double c = kGravity * 0.035 * 0.035 / std::pow(0.5, 4.0 / 3.0);
  const double us = 1.2 + 0.3 * kick, vs = -0.4 + 0.6 * kick;
  const double k1 = 2.0 / (1.0 + std::sqrt(1.0 + 4.0 * kick * c * std::hypot(us, vs)));
  const double u = us * k1, v = vs * k1;
  const double uf = u + 0.3 * dt / 2, vf = v + 0.6 * dt / 2;
  const double k2 = 2.0 / (1.0 + std::sqrt(1.0 + 4.0 * (dt / 2) * c * std::hypot(uf, vf)));

  integrate::kick_and_drift(f, 1, {dt, dt_prev, 2, 1e-3});
  EXPECT_NEAR(f.u[0], u, 1e-15);
  EXPECT_NEAR(f.v[0], v, 1e-15);
  EXPECT_NEAR(f.u_full[0], uf * k2, 1e-15);
  EXPECT_NEAR(f.v_full[0], vf * k2, 1e-15);
  EXPECT_NEAR(f.x[0], 10.0 + dt * u, 1e-13);
  EXPECT_NEAR(f.y[0], 20.0 + dt * v, 1e-13);
}

// Steady uniform flow on a slope S: a particle at Manning's velocity V = d^(2/3) S^(1/2) / n,
// driven by g S, keeps it through a kick of any length.
TEST(ManningFriction, KeepsManningsVelocityInSteadyUniformFlow) {
  const double n = 0.03, d = 0.8, slope = 0.002;
  const double speed = std::pow(d, 2.0 / 3.0) * std::sqrt(slope) / n;
  for (const double dt : {0.01, 1.0, 100.0}) {
    particles::FluidParticles f;
    f.add(0.0, 0.0, 1.0, kWaterDensity * d, 1.0);
    f.u[0] = speed, f.ax[0] = kGravity * slope, f.depth[0] = d, f.manning[0] = n;
    integrate::kick_and_drift(f, 1, {dt, dt, 2, 1e-3});
    EXPECT_NEAR(f.u[0], speed, 1e-12 * speed) << dt;
    EXPECT_EQ(f.v[0], 0.0);
  }
}

}  // namespace
