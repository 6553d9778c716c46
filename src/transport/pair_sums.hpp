// The pair sums of the diffusion's sub-steps and of its set-up's second pass, in one place so that
// both form them with the same operations (and so the same bits). Internal to src/transport.
#pragma once

namespace sphflood::transport {

// The normalised pair weight a_ij from the weight before normalisation, the two particles'
// lattice factors and (tensor) the clipped rank-one weight: one expression for the second pass's
// sums and for store_weights, so that the stored weights are those the sums used.
template <bool Tensor>
inline double final_weight(double weight, double norm_i, double norm_j, double aniso) {
  double a = weight * (0.5 * (norm_i + norm_j));
  if constexpr (Tensor) a += aniso;
  return a;
}

// A sub-step's pair sums over row i: sum_j a_ij (C_j - C_i) and (tensor) the gradient sum
// sum_j m_j (C_j - C_i) grad_bar W_ij of G_i, and whether any C_j differs from C_i (the limiter's
// quiet test). One pair at a time, in the one order and with the one set of operations that
// both loops forming them use (build_pairs' second pass for the first sub-step, the sub-step
// itself for the later ones), so that their bits are the same.
struct PairSums {
  double flux = 0.0, gx = 0.0, gy = 0.0;
  bool varies = false;
};
template <bool Tensor, typename PartnerNode>
inline void add_pair(PairSums& s, const PartnerNode& np, double ci, double a, double gdx, double gdy) {
  const double dc = np.c - ci;
  s.flux += a * dc;
  if constexpr (Tensor) {
    const double mdc = np.m * dc;
    s.gx += mdc * gdx;
    s.gy += mdc * gdy;
    s.varies |= dc != 0.0;
  }
}


}  // namespace sphflood::transport
