// Diffusivity models: constant and Elder tensors per particle [formulation §8].
#include "sphflood/transport/diffusivity.hpp"

#include <algorithm>
#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::transport {

DiffusivityModel diffusivity_model_from_name(const std::string& name) {
  if (name == "none") return DiffusivityModel::kNone;
  if (name == "constant") return DiffusivityModel::kConstant;
  if (name == "elder") return DiffusivityModel::kElder;
  throw InputError("transport.model must be \"none\", \"constant\" or \"elder\" (got \"" + name + "\")");
}

ShearVelocity shear_velocity_from_name(const std::string& name) {
  if (name == "manning") return ShearVelocity::kManning;
  if (name == "slope") return ShearVelocity::kSlope;
  throw InputError("transport.shear_velocity must be \"manning\" or \"slope\" (got \"" + name + "\")");
}

DiffusivityParameters DiffusivityParameters::isotropic_constant(double d) { return flow_aligned(d, d); }

DiffusivityParameters DiffusivityParameters::flow_aligned(double d_long, double d_trans) {
  DiffusivityParameters p;
  p.model = DiffusivityModel::kConstant;
  p.d_long = d_long;
  p.d_trans = d_trans;
  return p;
}

bool DiffusivityParameters::active() const {
  switch (model) {
    case DiffusivityModel::kNone: return false;
    case DiffusivityModel::kConstant: return d_long > 0.0 || d_trans > 0.0;
    case DiffusivityModel::kElder: return alpha_long > 0.0 || alpha_trans > 0.0 || background > 0.0;
  }
  return false;
}

bool DiffusivityParameters::isotropic() const {
  switch (model) {
    case DiffusivityModel::kNone: return true;
    case DiffusivityModel::kConstant: return d_long == d_trans;
    case DiffusivityModel::kElder: return alpha_long == alpha_trans;
  }
  return true;
}

void DiffusivityParameters::validate() const {
  const auto check = [](double v, const char* key) {
    if (!(v >= 0.0) || !std::isfinite(v))
      throw InputError(std::string(key) + " must be a finite value >= 0 (got " + std::to_string(v) + ")");
  };
  check(d_long, "transport.d_long");
  check(d_trans, "transport.d_trans");
  check(alpha_long, "transport.alpha_long");
  check(alpha_trans, "transport.alpha_trans");
  check(background, "transport.background");
  if (!(velocity_epsilon > 0.0)) throw InputError("transport.velocity_epsilon must be > 0 m/s");
}

void evaluate_diffusivity(const DiffusivityParameters& p, const particles::FluidParticles& f,
                          std::size_t n, int dim, DiffusivityField& out) {
  out.xx.resize(n);
  out.xy.resize(n);
  out.yy.resize(n);
  const double sqrt_g = std::sqrt(kGravity);
  const double eps = p.velocity_epsilon;
  // Per particle and independent; the reductions (max, and) do not depend on the order, so the
  // field is the same for any thread count.
  bool isotropic = true;
  double max_trace = 0.0;
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static) reduction(max : max_trace) \
    reduction(&& : isotropic)
  for (std::size_t i = 0; i < n; ++i) {
    double d_long = p.d_long, d_trans = p.d_trans;
    const double u = f.u_full[i], v = dim == 2 ? f.v_full[i] : 0.0;
    const double speed2 = u * u + v * v;
    if (p.model == DiffusivityModel::kElder) {
      const double d = std::max(f.depth[i], 0.0);
      double u_star = 0.0;
      if (p.shear == ShearVelocity::kManning) {
        // d^(1/6) as the cube root of the square root: the same to round-off, without pow.
        u_star = d > 0.0 ? sqrt_g * f.manning[i] * std::sqrt(speed2) / std::cbrt(std::sqrt(d)) : 0.0;
      } else {
        const double slope = std::hypot(f.bed_dx[i], dim == 2 ? f.bed_dy[i] : 0.0);
        u_star = std::sqrt(kGravity * d * slope);
      }
      d_long = p.alpha_long * u_star * d + p.background;
      d_trans = p.alpha_trans * u_star * d + p.background;
    } else if (p.model == DiffusivityModel::kNone) {
      d_long = d_trans = 0.0;
    }
    if (dim == 1) {
      out.xx[i] = d_long;
      out.xy[i] = 0.0;
      out.yy[i] = 0.0;
      max_trace = std::max(max_trace, d_long);
      continue;
    }
    if (d_long == d_trans || speed2 < eps * eps) {
      // Isotropic, or no defined flow direction: D = D_T I.
      out.xx[i] = out.yy[i] = d_trans;
      out.xy[i] = 0.0;
    } else {
      out.xx[i] = (d_long * u * u + d_trans * v * v) / speed2;
      out.xy[i] = (d_long - d_trans) * u * v / speed2;
      out.yy[i] = (d_trans * u * u + d_long * v * v) / speed2;
      isotropic = false;
    }
    max_trace = std::max(max_trace, out.xx[i] + out.yy[i]);
  }
  out.isotropic = isotropic;
  out.max_trace = max_trace;
}

}  // namespace sphflood::transport
