// SPH-SWE accelerations [formulation §2.2-2.5]: the internal force t_i as the sum of the named
// pair terms of swe/pair_terms.hpp over row i's neighbours within support and its wall ghosts,
// then the bed terms and the blend of the pressure forms, and the continuity rate psi_i.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>

#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/swe/pair_geometry.hpp"
#include "sphflood/swe/pair_terms.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::swe {
namespace {

// Pair c of a row's pairs within either support or of its wall segment.
[[gnu::always_inline]] inline PairGeometryTerms pair_at(const RowPairs& p, std::size_t c) {
  return {p.dx[c], p.dy[c], p.r2[c], p.r[c], p.dwi[c], p.dwj[c]};
}

// Row i's sums over its pairs: t_i, its depth terms alone (blended form) and psi_i.
struct ForceSums {
  double tx = 0.0, ty = 0.0;
  double tpx = 0.0, tpy = 0.0;
  double psi = 0.0;
};

// The pair terms of t_i and psi_i, chosen by the parameters once per pass. A new stabilisation
// term is a function in pair_terms.hpp and one line in add().
struct ForceTerms {
  bool lax_friedrichs_pi, monaghan_pi, blended;
  double eta2, alpha, guard;

  // Pi_ij for the velocity jump (ju, jv) across the pair [§2.3].
  [[gnu::always_inline]] double stabilisation(const PairSide& i, const PairSide& j, const PairGeometryTerms& g, double ju,
                       double jv) const {
    const double w = g.dx * ju + g.dy * jv;
    if (lax_friedrichs_pi) return lax_friedrichs(i, j, g, w, eta2);
    if (monaghan_pi) return monaghan(i, j, g, w, eta2, alpha);
    return 0.0;
  }

  [[gnu::always_inline]] void add(ForceSums& s, const PairSide& i, const PairSide& j, const PairGeometryTerms& g, double ju,
           double jv) const {
    const double pi_ij = stabilisation(i, j, g, ju, jv);
    double coef = pair_force(i, j, g, pi_ij);
    coef -= clumping_guard(i, j, g, guard);
    s.tx += coef * g.dx;
    s.ty += coef * g.dy;
    if (blended) {
      const double depth = depth_force(i, j, g);
      s.tpx += depth * g.dx;
      s.tpy += depth * g.dy;
    }
    s.psi += continuity(i, j, g);
  }
};

}  // namespace

// The force pass over the fluid rows: what it reads of the particles and the solver's per-row
// and per-step arrays, and the per-row steps.
template <int Dim>
class SweSolver::ForcePass {
 public:
  ForcePass(const SweSolver& s, particles::FluidParticles& f, SupportPairs* keep);
  void row(std::size_t i, PairScratch<PairGeometry<Dim>::kEitherColumns>& scratch, WallScratch& walls) const;

 private:
  using K = kernels::CubicSpline<Dim>;
  PairSide side(std::size_t j) const;
  PairSide wall_side(std::size_t i, const PairSide& si, std::size_t k) const;
  std::pair<double, double> velocity_jump(std::size_t i, std::size_t j, const PairSide& si, const PairSide& sj,
                                          const PairGeometryTerms& g) const;
  ForceSums pair_sums(std::size_t i, const PairSide& si, const RowPairs& p, const RowPairs& w) const;
  std::pair<double, double> accelerate(std::size_t i, double sx, double sy, bool with_eta) const;
  std::pair<double, double> acceleration(std::size_t i, const ForceSums& s) const;
  double spill_weight(std::size_t i) const;
  double guard_length(std::size_t row, double h) const;

  const SweSolver& s_;
  particles::FluidParticles& f_;
  PairGeometry<Dim> geometry_;
  ForceTerms terms_;
  bool muscl_, classical_, by_spacing_;
  double kappa_, lattice_;
  SupportPairs* keep_;
};

template <int Dim>
SweSolver::ForcePass<Dim>::ForcePass(const SweSolver& s, particles::FluidParticles& f, SupportPairs* keep)
    : s_(s), f_(f), geometry_(s.pair_inputs(f)),
      terms_{s.p_.stabilisation == Stabilisation::kLaxFriedrichs, s.p_.stabilisation == Stabilisation::kMonaghan,
             s.blended_, s.eta2_, s.p_.monaghan_alpha, s.p_.clumping_guard},
      muscl_(s.p_.muscl && s.p_.stabilisation != Stabilisation::kNone),
      classical_(s.p_.bed_model == BedModel::kClassical), by_spacing_(s.p_.scatter_density), kappa_(s.p_.kappa),
      lattice_(kernels::lattice_sum<Dim>(s.p_.kappa)),
      keep_(keep) {}

// The clumping guard's length: h, or with splitting (scatter density) the particle spacing
// l = kappa sqrt(S V) (l = h on an undisturbed lattice, S the lattice sum). A daughter keeps
// 0.9 h on a seventh of the area, and facing vertices of neighbouring hexagons sit 0.03-0.2
// h_parent apart, inside 0.4 h: the h-based guard pushed split lakes into motion.
template <int Dim>
[[gnu::always_inline]] inline double SweSolver::ForcePass<Dim>::guard_length(std::size_t row, double h) const {
  if (!by_spacing_) return h;
  const double v = s_.volume_[row];
  return Dim == 1 ? kappa_ * lattice_ * v : kappa_ * std::sqrt(lattice_ * v);
}

template <int Dim>
[[gnu::always_inline]] inline PairSide SweSolver::ForcePass<Dim>::side(std::size_t j) const {
  const double h = f_.h[j];
  return {f_.u_full[j], Dim == 2 ? f_.v_full[j] : 0.0, f_.depth[j], s_.speed_[j], s_.pressure_[j], f_.mass[j], h,
          guard_length(j, h), s_.volume_[j]};
}

// A private wall ghost [§4.1]: row i's depth, h, guard length and pressure factor (full
// weights), the ghost's velocity and mass, volume m_k / rho_i.
template <int Dim>
[[gnu::always_inline]] inline PairSide SweSolver::ForcePass<Dim>::wall_side(std::size_t i, const PairSide& si, std::size_t k) const {
  const double u = s_.vghosts_.u[k], v = s_.vghosts_.v[k], m = s_.vghosts_.mass[k];
  const double speed = std::sqrt(kGravity * si.depth) + std::sqrt(u * u + v * v);
  return {u, v, si.depth, speed, si.pressure, m, si.h, si.guard, m / f_.rho[i]};
}

// The velocity jump across a fluid pair: MUSCL-reconstructed [§2.4] where j has gradients
// (fluid neighbours and periodic images, the same water translated); mirror ghosts (row_source
// -1) and runs without MUSCL take the plain difference.
template <int Dim>
[[gnu::always_inline]] inline std::pair<double, double> SweSolver::ForcePass<Dim>::velocity_jump(std::size_t i, std::size_t j, const PairSide& si,
                                                                  const PairSide& sj,
                                                                  const PairGeometryTerms& g) const {
  double ju = si.u - sj.u, jv = si.v - sj.v;
  const std::int32_t source = s_.row_source_[j];
  if (!muscl_ || source < 0) return {ju, jv};
  const auto js = static_cast<std::size_t>(source);
  const double* gu = s_.grad_u_.data();
  const double* gv = s_.grad_v_.data();
  const double sui = Dim == 1 ? gu[i] * g.dx : gu[2 * i] * g.dx + gu[2 * i + 1] * g.dy;
  const double suj = Dim == 1 ? gu[js] * g.dx : gu[2 * js] * g.dx + gu[2 * js + 1] * g.dy;
  ju = muscl_jump(si.u, sj.u, sui, suj);
  if (Dim == 2) {
    const double svi = gv[2 * i] * g.dx + gv[2 * i + 1] * g.dy;
    const double svj = gv[2 * js] * g.dx + gv[2 * js + 1] * g.dy;
    jv = muscl_jump(si.v, sj.v, svi, svj);
  }
  return {ju, jv};
}

// t_i, its depth terms and psi_i over the fluid pairs, then the wall ghosts (the rows' last
// segment of pairs). Each pair's terms are summed where they are formed, in candidate order.
template <int Dim>
ForceSums SweSolver::ForcePass<Dim>::pair_sums(std::size_t i, const PairSide& si, const RowPairs& p,
                                              const RowPairs& w) const {
  ForceSums s;
  for (std::size_t c = 0; c < p.count; ++c) {
    const std::size_t j = p.j[c];
    const PairGeometryTerms g = pair_at(p, c);
    const PairSide sj = side(j);
    const auto [ju, jv] = velocity_jump(i, j, si, sj, g);
    terms_.add(s, si, sj, g, ju, jv);
  }
  for (std::size_t c = 0; c < w.count; ++c) {
    const PairGeometryTerms g = pair_at(w, c);
    const PairSide sk = wall_side(i, si, w.j[c]);
    terms_.add(s, si, sk, g, si.u - sk.u, si.v - sk.v);  // the wall is a jump: no MUSCL
  }
  return s;
}

// The acceleration from the internal force (sx, sy) and the bed; with_eta: the balanced form,
// whose t holds g grad b inside g grad eta (from the corrected surface gradient).
template <int Dim>
std::pair<double, double> SweSolver::ForcePass<Dim>::accelerate(std::size_t i, double sx, double sy,
                                                               bool with_eta) const {
  if (with_eta) {
    sx += kGravity * (Dim == 1 ? s_.grad_eta_[i] : s_.grad_eta_[2 * i]);
    if (Dim == 2) sy += kGravity * s_.grad_eta_[2 * i + 1];
  }
  double ax = -sx, ay = -sy;
  if (s_.flat_bed_) return {ax, ay};
  if (classical_) {
    // Classical depth-averaged SWE: a = -g grad(d + b) - t_Pi.
    if (!with_eta) {
      ax -= kGravity * f_.bed_dx[i];
      if (Dim == 2) ay -= kGravity * f_.bed_dy[i];
    }
    return {ax, ay};
  }
  // Bed-following (Rodriguez-Paz & Bonet), variational: a = -t - [(g + v.K.v - t.grad b) / (1 + |grad b|^2)] grad b.
  // Balanced, with t = g grad eta + t_Pi = (g grad d + t_Pi) + g grad b substituted:
  //   a = -t - [(v.K.v - t.grad b) / (1 + |grad b|^2)] grad b.
  const double ui = f_.u_full[i], vi = Dim == 2 ? f_.v_full[i] : 0.0;
  const double bx = f_.bed_dx[i], by = Dim == 2 ? f_.bed_dy[i] : 0.0;
  const double vkv = f_.bed_kxx[i] * ui * ui + 2.0 * f_.bed_kxy[i] * ui * vi + f_.bed_kyy[i] * vi * vi;
  const double g_term = with_eta ? 0.0 : kGravity;
  const double lambda = (g_term + vkv - (sx * bx + sy * by)) / (1.0 + bx * bx + by * by);
  ax -= lambda * bx;
  ay -= lambda * by;
  return {ax, ay};
}

// a_i for the pressure form [§2.2]. Blended: theta of the variational acceleration, 1 - theta
// of the balanced one, whose internal force is the pair sums without their depth terms (exactly
// Pi_ij and the guard: at rest both vanish and t - t_depth is exactly 0).
template <int Dim>
std::pair<double, double> SweSolver::ForcePass<Dim>::acceleration(std::size_t i, const ForceSums& s) const {
  if (!s_.blended_) return accelerate(i, s.tx, s.ty, s_.balanced_);
  const double ui = f_.u_full[i], vi = Dim == 2 ? f_.v_full[i] : 0.0;
  const double ci = std::sqrt(kGravity * f_.depth[i]);
  const double froude = f_.depth[i] > 0.0 ? std::sqrt(ui * ui + vi * vi) / ci : 1e300;
  const double theta =
      s_.unsupported_[i] ? 1.0 : std::max(blend_weight(froude, s_.p_.blend_froude), spill_weight(i));
  const auto [vx, vy] = accelerate(i, s.tx, s.ty, false);
  const auto [bx, by] = accelerate(i, s.tx - s.tpx, s.ty - s.tpy, true);
  return {theta * vx + (1.0 - theta) * bx, theta * vy + (1.0 - theta) * by};
}

// Weight of the variational form at a free edge that water would spill over: the balanced
// form's difference gradient sees a flat surface up to the last particle and exerts almost no
// force there, so a dam face holds its water back. An edge is where the kernel sum
// k_i = sum_j V_j grad_i W_ij is far from zero: |k| h is 0.56 in the edge row of a square
// lattice (h = 1.2 dx), 0.034 in the next, 0 inside, and 0.46 at a 1-D face; the weight ramps
// from 0.25 to 0.45, above what split daughters reach inside a lake. The edge spills when the
// bed 2 h beyond it (along -k) lies below its surface; a lake's shore, where the bed rises
// above the surface within the support, keeps the balanced form and stays at rest.
template <int Dim>
double SweSolver::ForcePass<Dim>::spill_weight(std::size_t i) const {
  const double k0 = s_.kernel_sum_[Dim * i], k1 = Dim == 2 ? s_.kernel_sum_[Dim * i + 1] : 0.0;
  const double norm = std::sqrt(k0 * k0 + k1 * k1);
  const double edge = std::clamp((norm * f_.h[i] - 0.25) / 0.2, 0.0, 1.0);
  if (!(edge > 0.0) || !(f_.depth[i] > 0.0)) return 0.0;
  double rise = 0.0;  // bed rise 2 h outwards
  if (!s_.flat_bed_) {
    const double ox = -k0 / norm, oy = -k1 / norm;
    rise = 2.0 * f_.h[i] * (f_.bed_dx[i] * ox + (Dim == 2 ? f_.bed_dy[i] * oy : 0.0));
  }
  const double spill = std::clamp(1.0 - rise / f_.depth[i], 0.0, 1.0);
  return edge * spill;
}

// Fluid row i: its pairs within either support and its wall ghosts, the pair sums, a_i and psi_i.
template <int Dim>
void SweSolver::ForcePass<Dim>::row(std::size_t i, PairScratch<PairGeometry<Dim>::kEitherColumns>& scratch,
                                    WallScratch& walls) const {
  const double inv_h = s_.inv_h_[i], dw_scale = s_.dw_scale_[i];
  const RowPairs p = geometry_.either_support(i, scratch, keep_);
  const RowPairs w = geometry_.wall_support(
      i, walls, [inv_h, dw_scale](double r) { return dw_scale * K::shape_derivative(r * inv_h) * (1.0 / r); });
  const ForceSums s = pair_sums(i, side(i), p, w);
  const auto [ax, ay] = acceleration(i, s);
  f_.ax[i] = ax;
  f_.ay[i] = Dim == 2 ? ay : 0.0;
  f_.psi[i] = s.psi;
}

// a_i = -t_i - [(g + v.K.v - t_i.grad b) / (1 + |grad b|^2)] grad b   (friction: time loop)
// t_i = sum_j m_j [(g/(2 rho_w Omega_i) + Pi_ij/2) grad_i W_ij(h_i)
//                 + (g/(2 rho_w Omega_j) + Pi_ij/2) grad_i W_ij(h_j)]
// psi_i = sum_j (m_j / rho_j) v_ij . grad_i W_ij(h_i)
// Each particle sums over all its neighbours and writes its own result once, so the result
// does not depend on the number of threads.
template <int Dim>
void SweSolver::forces_impl(particles::FluidParticles& f) {
  if (p_.keep_within)
    support_pairs_.fit(n_fluid_, offsets_[n_fluid_]);
  else
    support_pairs_.clear();
  const ForcePass<Dim> pass(*this, f, p_.keep_within ? &support_pairs_ : nullptr);
  struct Scratch {
    PairScratch<PairGeometry<Dim>::kEitherColumns> pairs;
    WallScratch walls;
  };
  for_each_row<Scratch>(n_fluid_, [&pass](std::size_t i, Scratch& s) { pass.row(i, s.pairs, s.walls); });
}

// Per-row quantities the pair loops read for every neighbour, computed once per row rather
// than once per pair: 1/h, the kernel-gradient scale sigma / h^(d+1), the volume m/rho and the
// signal speed sqrt(g d) + |v| of Pi_ij and the pressure factor g / (2 rho_w Omega) of the
// variational form (0 in the balanced form), for fluid rows and ghosts alike.
template <int Dim>
void SweSolver::row_terms_impl(const particles::FluidParticles& f) {
  using K = kernels::CubicSpline<Dim>;
  const std::size_t rows = f.size();
  inv_h_.resize(rows);
  dw_scale_.resize(rows);
  volume_.resize(rows);
  speed_.resize(rows);
  pressure_.resize(rows);
  constexpr double half_g = 0.5 * kGravity / kWaterDensity;
#pragma omp parallel for if (rows > kParallelMin) schedule(static)
  for (std::size_t r = 0; r < rows; ++r) {
    const typename K::AtH kernel(f.h[r]);
    inv_h_[r] = kernel.inv_h;
    dw_scale_[r] = kernel.dw_scale;
    volume_[r] = f.mass[r] / f.rho[r];
    const double u = f.u_full[r], v = Dim == 2 ? f.v_full[r] : 0.0;
    speed_[r] = std::sqrt(kGravity * f.depth[r]) + std::sqrt(u * u + v * v);
    pressure_[r] = balanced_ ? 0.0 : half_g / f.omega[r];
  }
}

void SweSolver::compute_accelerations(particles::FluidParticles& f) {
  const PhaseTimer timer(times_.forces);
  generate_virtual_ghosts(f);  // ghost velocities follow the current v_i
  if (p_.dim == 1)
    row_terms_impl<1>(f);
  else
    row_terms_impl<2>(f);
  const bool need_gradients = balanced_ || blended_ || (p_.muscl && p_.stabilisation != Stabilisation::kNone);
  if (p_.dim == 1) {
    if (need_gradients) gradients_impl<1>(f);
    forces_impl<1>(f);
  } else {
    if (need_gradients) gradients_impl<2>(f);
    forces_impl<2>(f);
  }
}

}  // namespace sphflood::swe
