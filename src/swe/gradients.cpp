// Corrected gradients of the velocity (MUSCL) and the surface (balanced form) [formulation §2.4],
// and the kernel sums of the blended form's spilling edges.
#include <cmath>
#include <cstdint>

#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/swe/pair_geometry.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::swe {
namespace {

// det M_i of the gradient correction (1 in a full lattice, about 0.5 in a free edge row, 0.25 at
// a corner, 0 for a particle alone or with one neighbour) below which the balanced form's
// difference gradient has no footing: such a particle takes the variational acceleration,
// which keeps its bed slope and friction (the balanced one leaves it coasting over the terrain).
constexpr double kMinFooting = 0.05;

// Row i's sums over its pairs: M_i = -sum_j V_j grad_i W_ij (x) x_ij, the uncorrected
// gradients sum_j V_j (phi_j - phi_i) grad_i W_ij of u, v and eta, and the kernel sum
// k_i = sum_j V_j grad_i W_ij (zero inside the water, towards it at a free edge).
struct GradientSums {
  double m00 = 0.0, m01 = 0.0, m10 = 0.0, m11 = 0.0;
  double gu0 = 0.0, gu1 = 0.0, gv0 = 0.0, gv1 = 0.0, ge0 = 0.0, ge1 = 0.0;
  double k0 = 0.0, k1 = 0.0;

  // A pair with volume V, grad_i W_ij = (wx, wy), x_ij = (dx, dy) and velocity differences
  // v_j - v_i = (du, dv): its moments, velocity-gradient and kernel-sum terms.
  void add(double V, double wx, double wy, double dx, double dy, double du, double dv) {
    m00 -= V * wx * dx;
    m01 -= V * wx * dy;
    m10 -= V * wy * dx;
    m11 -= V * wy * dy;
    gu0 += V * du * wx;
    gu1 += V * du * wy;
    gv0 += V * dv * wx;
    gv1 += V * dv * wy;
    k0 += V * wx;
    k1 += V * wy;
  }
  // The surface-gradient term, de = eta_j - eta_i.
  void add_surface(double V, double wx, double wy, double de) {
    ge0 += V * de * wx;
    ge1 += V * de * wy;
  }
  double det() const { return m00 * m11 - m01 * m10; }
};

}  // namespace

// The gradient pass over the fluid rows.
template <int Dim>
class SweSolver::GradientPass {
 public:
  GradientPass(SweSolver& s, const particles::FluidParticles& f);
  void row(std::size_t i, PairScratch<PairGeometry<Dim>::kOwnColumns>& scratch, WallScratch& walls) const;

 private:
  bool fluid_sums(std::size_t i, const RowPairs& p, GradientSums& s) const;
  void wall_sums(const RowPairs& w, std::size_t i, GradientSums& s) const;
  void store(std::size_t i, const GradientSums& s, bool beside_boundary, bool ghosts) const;

  SweSolver& s_;
  const particles::FluidParticles& f_;
  PairGeometry<Dim> geometry_;
};

template <int Dim>
SweSolver::GradientPass<Dim>::GradientPass(SweSolver& s, const particles::FluidParticles& f)
    : s_(s), f_(f),
      geometry_(s.pair_inputs(f)) {}

// The fluid pairs' terms; true if a ghost, buffer or periodic row is within the support.
template <int Dim>
bool SweSolver::GradientPass<Dim>::fluid_sums(std::size_t i, const RowPairs& p, GradientSums& s) const {
  const double* uf = f_.u_full.data();
  const double* vf = f_.v_full.data();
  const double eta_i = f_.depth[i] + f_.bed[i];
  bool beside_boundary = false;
  for (std::size_t c = 0; c < p.count; ++c) {
    const std::size_t j = p.j[c];
    const double V = s_.volume_[j], dx = p.dx[c], dy = p.dy[c];
    const double wx = p.dwi[c] * dx, wy = p.dwi[c] * dy;
    s.add(V, wx, wy, dx, dy, uf[j] - uf[i], vf[j] - vf[i]);
    s.add_surface(V, wx, wy, f_.depth[j] + f_.bed[j] - eta_i);
    beside_boundary |= j >= s_.n_fluid_;
  }
  return beside_boundary;
}

// Private wall ghosts: volume m_k / rho_i and the surface mirror-symmetric about the wall (no
// normal gradient of eta), whose slope along the wall is that of the fluid: a ghost at offset
// x_k - x_i carries eta_i + (g_f . t)((x_k - x_i) . t), g_f the corrected gradient from the
// fluid neighbours alone. Still water keeps g_f = 0 (a lake stays at rest on any bed); a flow
// down a slope along the wall keeps its driving surface slope (ghosts with eta_k = eta_i
// flattened it: uniform flow in a 100 m channel stood 1 % too deep).
template <int Dim>
void SweSolver::GradientPass<Dim>::wall_sums(const RowPairs& w, std::size_t i, GradientSums& s) const {
  if (w.count == 0) return;
  double gf0 = 0.0, gf1 = 0.0;
  const double det = s.det();
  if (Dim == 2 && std::abs(det) > 1e-6) {
    gf0 = (s.m11 * s.ge0 - s.m01 * s.ge1) / det;
    gf1 = (-s.m10 * s.ge0 + s.m00 * s.ge1) / det;
  }
  const auto& g = s_.vghosts_;
  for (std::size_t c = 0; c < w.count; ++c) {
    const std::size_t k = w.j[c];
    const double V = g.mass[k] / f_.rho[i], dx = w.dx[c], dy = w.dy[c];
    const double wx = w.dwi[c] * dx, wy = w.dwi[c] * dy;
    s.add(V, wx, wy, dx, dy, g.u[k] - f_.u_full[i], g.v[k] - f_.v_full[i]);
    if (gf0 != 0.0 || gf1 != 0.0) {
      const Vec2& n = (*s_.virtual_walls_)[g.wall[k]].n;
      const double tx = -n.y(), ty = n.x();
      s.add_surface(V, wx, wy, (gf0 * tx + gf1 * ty) * (-dx * tx - dy * ty));
    }
  }
}

// L_i = M_i^-1 (L = I if |det M| <= 1e-6) applied to the sums; the blended form's edge data.
template <int Dim>
void SweSolver::GradientPass<Dim>::store(std::size_t i, const GradientSums& s, bool beside_boundary,
                                         bool ghosts) const {
  const bool edges = s_.blended_;
  if (Dim == 1) {
    const double L = std::abs(s.m00) > 1e-6 ? 1.0 / s.m00 : 1.0;
    s_.grad_u_[i] = L * s.gu0;
    s_.grad_eta_[i] = L * s.ge0;
    if (edges) {
      s_.kernel_sum_[i] = beside_boundary ? 0.0 : s.k0;
      s_.unsupported_[i] = std::abs(s.m00) < kMinFooting;
    }
    return;
  }
  const double det = s.det();
  double l00 = 1, l01 = 0, l10 = 0, l11 = 1;
  if (std::abs(det) > 1e-6) {
    l00 = s.m11 / det;
    l01 = -s.m01 / det;
    l10 = -s.m10 / det;
    l11 = s.m00 / det;
  }
  s_.grad_u_[2 * i] = l00 * s.gu0 + l01 * s.gu1;
  s_.grad_u_[2 * i + 1] = l10 * s.gu0 + l11 * s.gu1;
  s_.grad_v_[2 * i] = l00 * s.gv0 + l01 * s.gv1;
  s_.grad_v_[2 * i + 1] = l10 * s.gv0 + l11 * s.gv1;
  s_.grad_eta_[2 * i] = l00 * s.ge0 + l01 * s.ge1;
  s_.grad_eta_[2 * i + 1] = l10 * s.ge0 + l11 * s.ge1;
  if (edges) {
    // Next to a wall or an open boundary the ghosts' and buffers' coverage, not a free
    // surface, makes k: no spilling edge there (it stirred a river at its inlet corners).
    const bool edge = !beside_boundary && !ghosts;
    s_.kernel_sum_[2 * i] = edge ? s.k0 : 0.0;
    s_.kernel_sum_[2 * i + 1] = edge ? s.k1 : 0.0;
    s_.unsupported_[i] = std::abs(det) < kMinFooting;
  }
}

template <int Dim>
void SweSolver::GradientPass<Dim>::row(std::size_t i, PairScratch<PairGeometry<Dim>::kOwnColumns>& scratch,
                                       WallScratch& walls) const {
  using K = kernels::CubicSpline<Dim>;
  const double inv_h = s_.inv_h_[i], dw_scale = s_.dw_scale_[i];
  const RowPairs p = geometry_.own_support(i, scratch);
  const RowPairs w = geometry_.wall_support(
      i, walls, [inv_h, dw_scale](double r) { return dw_scale * K::shape_derivative(r * inv_h) / r; });
  const bool ghosts = Dim == 2 && s_.vghost_offsets_[i + 1] > s_.vghost_offsets_[i];
  GradientSums s;
  const bool beside_boundary = fluid_sums(i, p, s);
  wall_sums(w, i, s);
  store(i, s, beside_boundary, ghosts);
}

// grad phi_i = L_i sum_j V_j (phi_j - phi_i) grad_i W_ij(h_i), L_i = M_i^-1 [§2.4], for u, v
// (MUSCL) and eta (balanced form).
template <int Dim>
void SweSolver::gradients_impl(const particles::FluidParticles& f) {
  // Every entry is written by the pass (grad_v only in 2-D), so no serial zeroing.
  grad_u_.resize(Dim * n_fluid_);
  grad_eta_.resize(Dim * n_fluid_);
  if (blended_) {
    kernel_sum_.resize(Dim * n_fluid_);
    unsupported_.resize(n_fluid_);
  }
  if (Dim == 1)
    grad_v_.assign(n_fluid_, 0.0);
  else
    grad_v_.resize(Dim * n_fluid_);
  const GradientPass<Dim> pass(*this, f);
  struct Scratch {
    PairScratch<PairGeometry<Dim>::kOwnColumns> pairs;
    WallScratch walls;
  };
  for_each_row<Scratch>(n_fluid_, [&pass](std::size_t i, Scratch& s) { pass.row(i, s.pairs, s.walls); });
}

template void SweSolver::gradients_impl<1>(const particles::FluidParticles&);
template void SweSolver::gradients_impl<2>(const particles::FluidParticles&);

}  // namespace sphflood::swe
