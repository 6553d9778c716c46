// BedLine: a 1-D bed (a profile of bed particles at regular spacing) for the 1-D solver.
#pragma once

#include <vector>

#include "sphflood/terrain/bed.hpp"

namespace sphflood::terrain {

// Bed particles at x_k = x0 + k dx with elevation b_k and Manning n_k, h_b = kappa dx. Sampled
// by the 1-D form of the `mls` operator: kernel-weighted quadratic least squares with weights
// dx W(|x_k - x|, h_b), exact for linear and quadratic profiles, with linear and constant
// fall-backs near the ends. The result uses BedSample's x components only.
class BedLine {
 public:
  BedLine(double x0, double dx, std::vector<double> elevation, std::vector<double> manning,
          double kappa_b = BedParticles::kDefaultKappa);

  BedSample sample(double x) const;
  double smoothing_length() const { return h_; }
  bool flat() const;

 private:
  double x0_, dx_, h_;
  std::vector<double> b_, n_;
};

}  // namespace sphflood::terrain
