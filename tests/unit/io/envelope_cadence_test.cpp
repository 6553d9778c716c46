// The envelopes' sampling cadence: a sample once the fastest signal has crossed the set share of
// a support, at once when forced, and after every step with travel 0.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/io/envelope_cadence.hpp"

namespace sphflood {
namespace {

// Two particles: one still and deep, one fast and dry; the state as the samplers take it.
struct TwoParticles {
  std::vector<double> x{0.0, 10.0}, y{0.0, 0.0}, mass{1.0, 1.0}, rho{kWaterDensity * 0.4, 0.0}, h{2.0, 4.0},
      h0{2.0, 4.0}, u{0.0, 3.0}, v{0.0, 4.0}, conc{0.0, 0.0}, bed{0.0, 0.0};
  io::ParticleFields fields() const { return {x, y, mass, rho, h, h0, u, v, conc, bed}; }
};

TEST(EnvelopeCadence, FastestSignalPerSupportIsTheLargestOverTheParticles) {
  const TwoParticles p;
  // Still particle: sqrt(9.81 * 0.4) / 2 = 0.990 1/s; fast one: (|(3, 4)| + 0) / 4 = 1.25 1/s.
  EXPECT_DOUBLE_EQ(io::fastest_signal_per_support(p.fields()), 1.25);
}

TEST(EnvelopeCadence, SamplesOnceTheSignalHasCrossedTheShareOfASupport) {
  const TwoParticles p;
  io::EnvelopeCadence cadence(0.5);
  // 1.25 1/s x 0.1 s = 0.125 of a support per step: due at the 4th step (0.5), then again.
  std::vector<bool> due;
  for (int step = 0; step < 8; ++step) due.push_back(cadence.due(p.fields(), 1.0, 0.1, false));
  EXPECT_EQ(due, (std::vector<bool>{false, false, false, true, false, false, false, true}));
  // Forced (an output time): due at once, and the count starts again.
  EXPECT_TRUE(cadence.due(p.fields(), 1.0, 0.0, true));
  EXPECT_DOUBLE_EQ(cadence.accumulated(), 0.0);
  EXPECT_FALSE(cadence.due(p.fields(), 1.0, 0.1, false));
  EXPECT_DOUBLE_EQ(cadence.accumulated(), 0.125);
}

TEST(EnvelopeCadence, AStepOverAnEventSamplesWhateverTheTravel) {
  const TwoParticles p;
  io::EnvelopeCadence cadence(0.5);
  cadence.add_event(0.15);  // a release at 0.15 s
  // Steps of 0.1 s ending at 0.1, 0.2, ...: the one over (0.1, 0.2] samples and restarts the
  // count, so travel next calls at 0.6 s (travel alone: at 0.4 and 0.8 s).
  std::vector<bool> due;
  for (int step = 1; step <= 8; ++step) due.push_back(cadence.due(p.fields(), 0.1 * step, 0.1, false));
  EXPECT_EQ(due, (std::vector<bool>{false, true, false, false, false, true, false, false}));
  io::EnvelopeCadence early(0.5);
  early.add_event(0.25);
  due.clear();
  for (int step = 1; step <= 4; ++step) due.push_back(early.due(p.fields(), 0.1 * step, 0.1, false));
  EXPECT_EQ(due, (std::vector<bool>{false, false, true, false}));
}

TEST(EnvelopeCadence, TravelZeroSamplesAfterEveryStep) {
  const TwoParticles p;
  io::EnvelopeCadence cadence(0.0);
  for (int step = 0; step < 5; ++step) EXPECT_TRUE(cadence.due(p.fields(), 1.0, 1e-6, false));
}

TEST(EnvelopeCadence, RestoredCountContinuesLikeTheUninterruptedOne) {
  const TwoParticles p;
  io::EnvelopeCadence a(0.5), b(0.5);
  for (int step = 0; step < 2; ++step) a.due(p.fields(), 1.0, 0.1, false);
  b.restore(a.accumulated());
  for (int step = 0; step < 6; ++step) EXPECT_EQ(a.due(p.fields(), 1.0, 0.1, false), b.due(p.fields(), 1.0, 0.1, false));
}

}  // namespace
}  // namespace sphflood
