// Diffusion-coefficient models: none, constant (isotropic or flow-aligned) and Elder's
// u*-scaled tensor per particle [formulation §8; Elder 1959; Fischer et al. 1979].
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::transport {

enum class DiffusivityModel {
  kNone,      // "none": no diffusion at all (no neighbour pass, no arrays touched)
  kConstant,  // "constant": D_L along the flow, D_T across it (equal: isotropic D)
  kElder,     // "elder": D_L = alpha_L u* d + D_0, D_T = alpha_T u* d + D_0
};
DiffusivityModel diffusivity_model_from_name(const std::string& name);

// How the Elder model obtains the shear velocity u*.
enum class ShearVelocity {
  kManning,  // "manning": u* = sqrt(g) n |v| / d^(1/6)  (bed shear of Manning friction)
  kSlope,    // "slope":   u* = sqrt(g d S), S = |grad b| at the particle (uniform-flow balance)
};
ShearVelocity shear_velocity_from_name(const std::string& name);

struct DiffusivityParameters {
  DiffusivityModel model = DiffusivityModel::kNone;
  double d_long = 0.0;    // m^2/s, constant model, along the flow
  double d_trans = 0.0;   // m^2/s, constant model, across the flow
  double alpha_long = 5.93;  // Elder (1959), logarithmic profile, wide channel
  double alpha_trans = 0.6;  // Fischer et al. (1979), natural streams (0.15 straight flumes)
  double background = 0.0;   // m^2/s, D_0 added isotropically (molecular / wind mixing)
  ShearVelocity shear = ShearVelocity::kManning;
  // Below this speed the flow direction is undefined and the tensor is taken isotropic,
  // D = D_T I [formulation §8, zero-velocity limit].
  double velocity_epsilon = 1e-6;  // m/s

  // The constant model with D_L = D_T = D (isotropic), or flow-aligned D_L, D_T.
  static DiffusivityParameters isotropic_constant(double d);
  static DiffusivityParameters flow_aligned(double d_long, double d_trans);

  // False when every particle's D is identically zero: the run does no diffusion work.
  bool active() const;
  // True when D is isotropic at every particle whatever the flow (D_L = D_T).
  bool isotropic() const;
  // Throws InputError (naming the scene key) for negative or non-finite values.
  void validate() const;
};

// D_i = D_L e e + D_T (I - e e), e = v_i / |v_i|, per fluid particle:
//   D_xx = (D_L u^2 + D_T v^2)/|v|^2, D_xy = (D_L - D_T) u v/|v|^2, D_yy = (D_T u^2 + D_L v^2)/|v|^2.
// In 1-D only D_xx = D_L is used.
struct DiffusivityField {
  std::vector<double> xx, xy, yy;  // m^2/s
  bool isotropic = true;           // xy == 0 and xx == yy everywhere
  double max_trace = 0.0;          // m^2/s, the largest D_xx + D_yy
};

// Evaluates the model at the current state (u_full, v_full, depth, manning, bed slope) of the
// first n fluid particles.
void evaluate_diffusivity(const DiffusivityParameters& p, const particles::FluidParticles& f,
                          std::size_t n, int dim, DiffusivityField& out);

}  // namespace sphflood::transport
