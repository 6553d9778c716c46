// When the envelopes sample the output grid: after enough signal travel, not after every step.
#pragma once

#include <vector>

#include "sphflood/io/field_sampler.hpp"

namespace sphflood::io {

// The sampled fields are Shepard averages over the particles' supports 2 h0, so at a pixel they
// change only as fast as a signal (|v| + sqrt(g d)) crosses a support. The cadence sums, step by
// step, dt max_j (|v_j| + sqrt(g d_j)) / h0_j and calls for a sample once it reaches `travel`
// (0: after every step); a CFL 0.2 step covers up to a fifth of a support.
class EnvelopeCadence {
 public:
  explicit EnvelopeCadence(double travel) : travel_(travel) {}  // output.envelope_travel

  // A time at which the state jumps (a source released, a spill started): the step that
  // reaches it samples, whatever the travel, so that nothing it sets is seen late.
  void add_event(double t);

  // After a step of dt to the state `f` at time t: whether to sample the grid now. `force`
  // (t = 0, the output times) always samples, as does a step over an event; a sample restarts
  // the count.
  bool due(const ParticleFields& f, double t, double dt, bool force);

  // The travel since the last sample, for checkpoints.
  double accumulated() const { return accumulated_; }
  void restore(double accumulated) { accumulated_ = accumulated; }

 private:
  double travel_;
  double accumulated_ = 0.0;
  std::vector<double> events_;  // ascending
};

// max_j (|v_j| + sqrt(g d_j)) / h0_j over the particles (1/s); the same bits for any thread count.
double fastest_signal_per_support(const ParticleFields& f);

}  // namespace sphflood::io
