// Pollutant diffusion: pair coefficients, explicit isotropic and flux-corrected tensor sub-steps,
// backward Euler by conjugate gradients [formulation §7].
#include "sphflood/transport/diffusion.hpp"

#include <omp.h>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/swe/swe_solver.hpp"

namespace sphflood::transport {
namespace {

// Per-thread scratch of build_pairs, one row's candidates at a time: the candidates' row
// records, copied whole (one 64-byte load and store each), and the terms of the row sums N_i
// and B_i.
template <typename Row>
struct FluxScratch {
  std::vector<Row> rows;
  std::vector<double> sn, sxx, sxy, syy;
  void fit(std::size_t candidates) {
    if (rows.size() >= candidates) return;
    rows.resize(candidates);
    for (auto* a : {&sn, &sxx, &sxy, &syy}) a->resize(candidates);
  }
};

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

}  // namespace

PairMean pair_mean_from_name(const std::string& name) {
  if (name == "arithmetic") return PairMean::kArithmetic;
  if (name == "harmonic") return PairMean::kHarmonic;
  throw InputError("transport.pair_mean must be \"arithmetic\" or \"harmonic\" (got \"" + name + "\")");
}

DiffusionOperator diffusion_operator_from_name(const std::string& name) {
  if (name == "isotropic") return DiffusionOperator::kIsotropic;
  if (name == "tensor") return DiffusionOperator::kTensor;
  if (name == "auto") return DiffusionOperator::kAuto;
  throw InputError("transport.operator must be \"auto\", \"isotropic\" or \"tensor\" (got \"" + name + "\")");
}

std::string to_string(DiffusionOperator op) {
  switch (op) {
    case DiffusionOperator::kIsotropic: return "isotropic";
    case DiffusionOperator::kTensor: return "tensor";
    case DiffusionOperator::kAuto: return "auto";
  }
  return "?";
}

DiffusionStepping diffusion_stepping_from_name(const std::string& name) {
  if (name == "explicit") return DiffusionStepping::kExplicit;
  if (name == "implicit") return DiffusionStepping::kImplicit;
  if (name == "auto") return DiffusionStepping::kAuto;
  throw InputError("transport.stepping must be \"auto\", \"explicit\" or \"implicit\" (got \"" + name + "\")");
}

Diffusion::Diffusion(DiffusionSettings settings) : s_(settings) {
  if (!(s_.safety > 0.0 && s_.safety <= 1.0)) throw InputError("diffusion safety factor must be in (0, 1]");
  if (s_.implicit_above < 1) throw InputError("transport.implicit_above must be >= 1 sub-step");
  if (s_.dim != 1 && s_.dim != 2) throw InputError("diffusion: dimension must be 1 or 2");
}

// Pair coefficients, computed so that the entry of (i, j) in row i and that of (j, i) in row j
// are bitwise equal (every product and sum is written symmetrically in i and j): the pairwise
// exchanges then cancel exactly and the pollutant mass is conserved to the last bits.
//   a_ij = (m_i m_j / (rho_i rho_j)) K_ij F_ij,  F_ij = -(x_ij . grad_bar W_ij) / (r^2 + eta^2),
// with K_ij the pair mean of rho D (isotropic), or for a tensor the Espanol-Revenga weight
// (d + 2) e.K.e - tr K with K = (rho_i D_i + rho_j D_j) / 2, clipped at zero (§7.3).
//
// Two passes over the pairs. The first takes the candidates within either support and their
// kernel-gradient factor g_ij from the force pass (same positions and h: the kernels are not
// evaluated again), forms F_ij and grad_bar W_ij = g_ij x_ij, sums the
// per-particle lattice factors N_i and B_i over them, and writes every pair term that does not
// need N_j: the isotropic weight before normalisation, the clipped rank-one weight b_ij and
// grad_bar W_ij. Candidate c of row i has slot offsets[i] + c in the pair arrays, the slot the
// shared lists give it; a candidate that carries no flux (a wall ghost, or the particle's own
// periodic image) keeps its slot with zero weights and i as its partner, so that no loop needs
// a write position that depends on the previous candidate. The second pass applies the
// normalisation (0.5 (N_i^-1 + N_j^-1), known only once every N_j is), sums the positivity
// bound and the first sub-step's pair sums; the normalised weights are stored (store_weights)
// only when a later sub-step or the implicit step reads them. The sub-steps then read only the
// pair arrays.
template <int Dim, bool Tensor>
void Diffusion::build_pairs(const particles::FluidParticles& f, std::size_t n,
                            const DiffusivityField& d,
                            std::span<const std::size_t> offsets,
                            std::span<const std::int32_t> row_source,
                            const CandidatePairs& pairs) {
  const std::size_t entries = offsets[n];
  const std::size_t rows = f.size();
  const bool parallel = n > swe::kParallelMin;
  // The pair arrays get 1/8 headroom when they grow: the candidate count creeps up as the water
  // spreads (h grows), and a doubling reallocation would copy and first-touch them again.
  const auto fit = [entries](auto& a) {
    if (a.capacity() < entries) a.reserve(entries + entries / 8);
    a.resize(entries);
  };
  fit(partner_);
  fit(weight_);
  row_end_.resize(n);
  row_sum_.resize(n);
  node_.resize(n);
  first_flux_.resize(n);
  if (Tensor) {
    first_gx_.resize(n);
    first_gy_.resize(n);
    varies_.resize(n);
  }
  if (!Tensor) inv_mass_.resize(n);
  rd_.resize(n);
  row_data_.resize(rows);
  if (Tensor) {
    fit(gdx_);
    fit(gdy_);
    fit(aniso_);
    corr_xx_.resize(n);
    corr_xy_.resize(n);
    corr_yy_.resize(n);
    rxx_.resize(n);
    rxy_.resize(n);
    ryy_.resize(n);
  }
  // Per fluid particle: rho D (isotropic) or the tensor split D_i = lambda_i I + R_i, lambda_i
  // the smaller eigenvalue (D_T for a flow-aligned tensor), R_i = D_i - lambda_i I positive
  // semi-definite of rank <= 1 ((D_L - D_T) e e); rd_ = rho lambda and kr = rho R. With them,
  // per row, what the pair loop reads of a neighbour, in one cache line. A periodic image takes
  // h, m and rho of its original p (the ghost rows carry copies), so that the pair (i, j) and
  // its mirror (p, image of i) see the same numbers; rho lambda and rho R are those of the flux
  // partner p (zero for a wall ghost, which carries no flux). A fluid row is its own partner
  // (checked: the pair loop relies on it), so its record is formed in the same loop; the ghost
  // rows' records follow once every fluid row's values are in. C and m also go into node_ here
  // for the second pass.
  const std::size_t n_source = row_source.size();
  bool own_source = n_source >= n;
  const auto record = [&](std::size_t r, std::size_t q, bool flux) {
    RowData& e = row_data_[r];
    e.x = f.x[r];
    e.y = Dim == 2 ? f.y[r] : 0.0;
    e.h = f.h[q];
    e.volume = f.mass[q] / f.rho[q];
    e.rd = flux ? rd_[q] : 0.0;
    e.kxx = Tensor && flux ? f.rho[q] * rxx_[q] : 0.0;
    e.kxy = Tensor && flux ? f.rho[q] * rxy_[q] : 0.0;
    e.kyy = Tensor && flux ? f.rho[q] * ryy_[q] : 0.0;
  };
  Node* __restrict node = node_.data();
#pragma omp parallel for if (parallel) schedule(static) reduction(&& : own_source)
  for (std::size_t i = 0; i < n; ++i) {
    if (!Tensor) {
      inv_mass_[i] = 1.0 / f.mass[i];  // read only by the isotropic sub-step
      rd_[i] = f.rho[i] * d.xx[i];
    } else {
      const double half_tr = 0.5 * (d.xx[i] + d.yy[i]), half_diff = 0.5 * (d.xx[i] - d.yy[i]);
      const double lambda = std::max(0.0, half_tr - std::sqrt(half_diff * half_diff + d.xy[i] * d.xy[i]));
      rd_[i] = f.rho[i] * lambda;
      rxx_[i] = d.xx[i] - lambda;
      rxy_[i] = d.xy[i];
      ryy_[i] = d.yy[i] - lambda;
    }
    own_source = own_source && i < n_source && row_source[i] == static_cast<std::int32_t>(i);
    record(i, i, true);
    node[i].c = f.conc[i];
    node[i].m = f.mass[i];
  }
#pragma omp parallel for if (parallel) schedule(static)
  for (std::size_t r = n; r < rows; ++r) {
    const std::int32_t p = r < n_source ? row_source[r] : -1;
    record(r, p >= 0 ? static_cast<std::size_t>(p) : r, p >= 0);
  }
  if (!own_source) throw NumericalError("diffusion: row_source must name each fluid row itself");

  // Pass 1. Lattice normalisation of the isotropic operator: on any particle arrangement the
  // pair sum N_i = (1/d) sum_j V_j r_ij^2 F_ij approximates 1 (it is 1 for the continuous kernel
  // with eta = 0), but with h = 1.2 dx it is 1.008 in 1-D: a resolution-independent bias of D
  // that keeps the error from converging. Scaling each pair by the mean of 1 / N_i and 1 / N_j
  // removes it while keeping the pair weights symmetric and non-negative. Wall ghosts count in
  // N_i (the support is full there); at a wet/dry edge the factor is capped.
  // Tensor operator: the high-order flux's lattice bias. Its gradient G_i reproduces B_i grad C
  // for a linear C, B_i = -sum_j V_j x_ij (x) grad_bar W_ij (~ I), and its symmetric divergence
  // carries about the same factor, beta_i = tr(B_i) / d: on a regular lattice with h = 1.2 dx
  // the measured effective tensor was 0.982 D. G_i is therefore multiplied by M_i = B_i^-1 /
  // beta_i. Any per-particle scaling of q_i keeps the pair fluxes antisymmetric (they are
  // symmetric in q_i, q_j). Where the support is truncated (a wet/dry edge: beta_i < 0.9) or B_i
  // is ill-conditioned, M_i = I. Wall ghosts count in B_i (the support is full there).
  const bool harmonic = s_.mean == PairMean::kHarmonic && !Tensor;
  const std::span<const std::uint32_t> within = pairs.index, within_count = pairs.count;
  const std::span<const double> within_grad = pairs.gradient;
  if (within_count.size() < n || within.size() < entries || within_grad.size() < entries)
    throw NumericalError("diffusion: the shared candidate lists do not match the neighbour lists");
  // Local restrict pointers: the compiler cannot otherwise tell that the stores into the pair
  // arrays leave the other arrays (and the vectors' own pointers) alone.
  const RowData* __restrict row = row_data_.data();
  const std::int32_t* __restrict source = row_source.data();
  std::int32_t* __restrict partner = partner_.data();
  double* __restrict weight = weight_.data();
  double* __restrict aniso = aniso_.data();
  double* __restrict gdx = gdx_.data();
  double* __restrict gdy = gdy_.data();
  swe::for_each_row<FluxScratch<RowData>>(n, [&](std::size_t i, FluxScratch<RowData>& w) {
      const RowData& ri = row[i];
      const double xi = ri.x, yi = ri.y, hi = ri.h;
      const double vi = ri.volume, rdi = ri.rd;
      // The candidates within either support and their kernel-gradient factor g = dw / r, as
      // the pair layer kept them for the force pass (swe::SupportPairs). Three loops: the neighbours' row records are copied
      // whole into the scratch (one 64-byte load and store each, which measured faster than
      // copying their fields one by one or gathering them), the pair terms are formed from it
      // and written in a vectorised loop (GCC transposes the records), and the row sums are
      // added in candidate order last. Every candidate gets its slot k = offsets[i] + c; a
      // wall ghost or the particle's own periodic image carries no flux, so its weights and
      // gradient are 0 and i stands in as its partner (every read stays in range and adds 0).
      w.fit(offsets[i + 1] - offsets[i]);
      const std::size_t count = within_count[i], o = offsets[i];
      const std::uint32_t* __restrict near = within.data() + o;
      const double* __restrict grad = within_grad.data() + o;
      RowData* __restrict rc = w.rows.data();
      std::int32_t* __restrict partner_i = partner + o;
      for (std::size_t c = 0; c < count; ++c) {
        const std::size_t j = near[c];
        rc[c] = row[j];
        // A fluid row is its own flux source (only ghost rows need the look-up); rows beyond
        // row_source carry no flux.
        const std::int32_t p = j < n ? static_cast<std::int32_t>(j) : j < n_source ? source[j] : -1;
        const bool flux = (p >= 0) & (static_cast<std::size_t>(p) != i);
        partner_i[c] = flux ? p : static_cast<std::int32_t>(i);
      }
      double* __restrict sn = w.sn.data();
      double* __restrict sxx = w.sxx.data();
      double* __restrict sxy = w.sxy.data();
      double* __restrict syy = w.syy.data();
      double* __restrict weight_i = weight + o;
      double* __restrict aniso_i = aniso + o;
      double* __restrict gdx_i = gdx + o;
      double* __restrict gdy_i = gdy + o;
      const double kxx_i = ri.kxx, kxy_i = ri.kxy, kyy_i = ri.kyy;
      // The arrays are disjoint (scratch and this row's segments of the pair arrays), which
      // GCC would otherwise check at run time with more tests than it allows.
#pragma GCC ivdep
      for (std::size_t c = 0; c < count; ++c) {
        const RowData& rj = rc[c];
        const double dx = xi - rj.x, dy = Dim == 2 ? yi - rj.y : 0.0;
        const double h_bar = 0.5 * (hi + rj.h);
        const double r2 = dx * dx + dy * dy;
        const double t = grad[c] / (r2 + 0.01 * h_bar * h_bar);
        const double F = -r2 * t;
        const double vj = rj.volume;
        const bool flux = partner_i[c] != static_cast<std::int32_t>(i);
        sn[c] = vj * r2 * F;
        // Isotropic part without the normalisation (pass 2): Cleary-Monaghan with the pair mean
        // of rho D (rho lambda for a tensor). The harmonic mean's quotient is formed for every
        // pair and then selected (a conditional division is not vectorised).
        const double rdj = rj.rd, rd_sum = rdi + rdj;
        const double harm = 4.0 * (rdi * rdj) / rd_sum;
        const double kij = !harmonic ? rd_sum : (rd_sum > 0.0 ? harm : 0.0);
        const double volumes = vi * vj;
        weight_i[c] = flux ? volumes * kij * F : 0.0;  // times the normalisation in pass 2
        if constexpr (Tensor) {
          const double g = grad[c];
          const double v = -vj * g;
          sxx[c] = v * dx * dx;
          sxy[c] = v * dx * dy;
          syy[c] = v * dy * dy;
          // Rank-one part: Espanol-Revenga weight clipped at zero (the monotone low-order flux),
          // with F_ij / r^2 = -t (F >= 0, so the clip commutes with the factor F).
          const double kxx = 0.5 * (kxx_i + rj.kxx);
          const double kxy = 0.5 * (kxy_i + rj.kxy);
          const double kyy = 0.5 * (kyy_i + rj.kyy);
          const double quad = dx * dx * kxx + 2.0 * (dx * dy) * kxy + dy * dy * kyy;
          // max(w, 0) as (w + |w|) / 2 (exact).
          const double er = -((Dim + 2) * quad) * t - (kxx + kyy) * F;
          aniso_i[c] = flux ? volumes * (0.5 * (er + std::abs(er))) : 0.0;
          gdx_i[c] = flux ? g * dx : 0.0;
          gdy_i[c] = flux ? g * dy : 0.0;
        }
      }
      double sum = 0.0, bxx = 0.0, bxy = 0.0, byy = 0.0;
      for (std::size_t c = 0; c < count; ++c) {
        sum += sn[c];
        if constexpr (Tensor) {
          bxx += sxx[c];
          bxy += sxy[c];
          byy += syy[c];
        }
      }
      row_end_[i] = o + count;
      node_[i].norm = s_.lattice_correction ? std::clamp(Dim / sum, 2.0 / 3.0, 1.5) : 1.0;
      if (!Tensor) return;
      corr_xx_[i] = 1.0;
      corr_xy_[i] = 0.0;
      corr_yy_[i] = 1.0;
      const double beta = 0.5 * (bxx + byy), det = bxx * byy - bxy * bxy;
      if (s_.lattice_correction && beta > 0.9 && det > 0.5 * beta * beta) {
        corr_xx_[i] = byy / (det * beta);
        corr_xy_[i] = -bxy / (det * beta);
        corr_yy_[i] = bxx / (det * beta);
      }
  });

  // Pass 2: the normalisation of the isotropic part, which needs N_j of the neighbours. The
  // sums of the first sub-step need no tau and are formed here with the final weights, by the
  // sub-step's own add_pair (so the bits are the same): the sub-step then skips that pass over
  // the pairs.
#pragma omp parallel for if (parallel) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double norm_i = node[i].norm, ci = node[i].c;
    double sum = 0.0;
    PairSums ps;
    for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) {
      const Node& np = node[partner[k]];
      const double a = final_weight<Tensor>(weight[k], norm_i, np.norm, Tensor ? aniso[k] : 0.0);
      sum += a;
      add_pair<Tensor>(ps, np, ci, a, Tensor ? gdx[k] : 0.0, Tensor ? gdy[k] : 0.0);
    }
    row_sum_[i] = sum / f.mass[i];
    first_flux_[i] = ps.flux;
    if constexpr (Tensor) {
      first_gx_[i] = ps.gx;
      first_gy_[i] = ps.gy;
      varies_[i] = ps.varies;
    }
  }
}

// The final weights a_ij (pass 2 forms them for its sums without storing them): only the sub-steps
// after the first and the implicit step read them. The same operations as pass 2, so the same bits.
template <bool Tensor>
void Diffusion::store_weights(std::size_t n, std::span<const std::size_t> offsets) {
  const std::int32_t* __restrict partner = partner_.data();
  double* __restrict weight = weight_.data();
  const double* __restrict aniso = aniso_.data();
  const Node* __restrict node = node_.data();
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double norm_i = node[i].norm;
    for (std::size_t k = offsets[i]; k < row_end_[i]; ++k)
      weight[k] = final_weight<Tensor>(weight[k], norm_i, node[partner[k]].norm, Tensor ? aniso[k] : 0.0);
  }
}

// C_i <- C_i + (tau / m_i) sum_j a_ij (C_j - C_i): a convex combination for tau sum_j w_ij <= 1.
// `first`: c is the C that build_pairs saw, whose pair sums it formed.
void Diffusion::explicit_isotropic_step(std::vector<double>& c, std::size_t n,
                                        std::span<const std::size_t> offsets, double tau, bool first) {
  next_.resize(n);
  const double* __restrict cc = c.data();
  const double* __restrict w = weight_.data();
  const std::int32_t* __restrict partner = partner_.data();
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double ci = cc[i];
    double flux = 0.0;
    if (first)
      flux = first_flux_[i];
    else
      for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) flux += w[k] * (cc[partner[k]] - ci);
    next_[i] = ci + tau * flux * inv_mass_[i];
  }
  c.swap(next_);
}

// One flux-corrected sub-step [formulation §7.5; Zalesak 1979] for D = lambda I + R:
//   low order  C^L_i = C_i + (tau / m_i) sum_j (a_ij + b_ij) (C_j - C_i), a_ij the isotropic
//              Cleary-Monaghan weight of lambda, b_ij the clipped Espanol-Revenga weight of R
//              (all >= 0: monotone);
//   high order for the R part: H_ij = m_i m_j (q_i / rho_i + q_j / rho_j) . grad_bar W_ij,
//              q = R M G, G_i = (1 / rho_i) sum_j m_j (C_j - C_i) grad_bar W_ij [Biriukov & Price 2019];
//   A_ij = tau (H_ij - b_ij (C_j - C_i)) (antisymmetric), limited pair by pair so that C_i stays
//   within the extrema of C and C^L over i and its neighbours.
// Only the rank-one part goes through the limiter: the isotropic part keeps the compact
// Cleary-Monaghan stencil, which damps grid-scale noise that the two-first-derivatives form
// cannot see (on the 2-D disc with D = 10 m^2/s: E1 0.006 against 0.025 for the full tensor
// through Biriukov-Price).
template <int Dim>
std::size_t Diffusion::explicit_tensor_step(const particles::FluidParticles& f, std::vector<double>& c,
                                            std::size_t n,
                                            std::span<const std::size_t> offsets, double tau, bool first) {
  next_.resize(n);
  bound_lo_.resize(n);
  bound_hi_.resize(n);
  if (anti_.capacity() < offsets[n]) anti_.reserve(offsets[n] + offsets[n] / 8);
  anti_.resize(offsets[n]);
  const bool parallel = n > swe::kParallelMin;
  const std::int32_t* __restrict partner = partner_.data();
  const double* __restrict w = weight_.data();
  const double* __restrict gdx = gdx_.data();
  const double* __restrict gdy = gdy_.data();
  const double* __restrict aniso = aniso_.data();
  double* __restrict anti = anti_.data();
  // Every loop below reads the partners' values from node_ (one cache line per partner) or, the
  // last, their limits from limit_ (four partners per line), and writes only its own particle's.
  // `first`: c is the C that build_pairs saw, which also set node_'s C and m and formed the
  // first loop's pair sums.
  Node* node = node_.data();
  limit_.resize(n);
  Limit* limit = limit_.data();
  std::uint8_t* varies = varies_.data();
  calm_.resize(n);
  if (!first) {
#pragma omp parallel for if (parallel) schedule(static)
    for (std::size_t i = 0; i < n; ++i) node[i].c = c[i];
  }
#pragma omp parallel for if (parallel) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double ci = node[i].c, mi = node[i].m;
    double flux = 0.0, gx = 0.0, gy = 0.0;
    if (first) {
      flux = first_flux_[i];
      gx = first_gx_[i];
      gy = first_gy_[i];
    } else {
      PairSums ps;
      for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) add_pair<true>(ps, node[partner[k]], ci, w[k], gdx[k], gdy[k]);
      flux = ps.flux;
      gx = ps.gx;
      gy = ps.gy;
      varies[i] = ps.varies;
    }
    const double low = ci + tau * flux / mi;
    node[i].low = low;
    node[i].hi = std::max(ci, low);
    node[i].lo = std::min(ci, low);
    // Corrected gradient M_i G_i (see build_pairs).
    const double gxr = gx / f.rho[i], gyr = gy / f.rho[i];
    gx = corr_xx_[i] * gxr + corr_xy_[i] * gyr;
    gy = corr_xy_[i] * gxr + corr_yy_[i] * gyr;
    // q_i / rho_i, stored directly.
    node[i].qx = (rxx_[i] * gx + rxy_[i] * gy) / f.rho[i];
    node[i].qy = Dim == 2 ? (rxy_[i] * gx + ryy_[i] * gy) / f.rho[i] : 0.0;
  }
  // A quiet particle: C_j = C_i for all its partners j, and likewise for each partner's own
  // partners. Then every pair sum of i and of its partners is exactly zero (G = 0, so q = 0),
  // every antidiffusive flux of i is tau (0 - b_ij 0) = 0, P+ = P- = 0 and R+ = R- = 1, and the
  // update is C^L_i = C_i: the two pair loops below would produce exactly that, so they are
  // skipped (the same bits; in a forecast most of the water is clean or uniformly mixed). The
  // partners' flags are read only for a particle that is itself uniform.
  std::size_t quiet = 0;
#pragma omp parallel for if (parallel) schedule(static) reduction(+ : quiet)
  for (std::size_t i = 0; i < n; ++i) {
    const double ci = node[i].c, m = node[i].m, qxi = node[i].qx, qyi = node[i].qy, low_i = node[i].low;
    double pp = 0.0, pm = 0.0;
    double c_max = node[i].hi, c_min = node[i].lo;
    bool calm = varies[i] == 0;
    for (std::size_t k = offsets[i]; calm && k < row_end_[i]; ++k) calm = varies[partner[k]] == 0;
    calm_[i] = calm;
    if (calm) {
      // Its own extrema bound the last loop's clamp: C^L_i lies within them, as it lies within
      // the neighbourhood's, so the clamp returns it alike.
      ++quiet;
      limit[i] = Limit{1.0, 1.0};
      bound_lo_[i] = c_min;
      bound_hi_[i] = c_max;
      continue;
    }
    for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) {
      const Node& np = node[partner[k]];
      const double high = (m * np.m) * ((qxi + np.qx) * gdx[k] + (qyi + np.qy) * gdy[k]);
      const double a = tau * (high - aniso[k] * (np.c - ci));
      anti[k] = a;
      // max(a, 0) as (a + |a|) / 2 and min(a, 0) as the rest, both exact and branch-free (GCC
      // made a branch of one of them, on a sign that follows no pattern).
      const double a_plus = 0.5 * (a + std::abs(a));
      pp += a_plus;
      pm += a - a_plus;
      c_max = std::max(c_max, np.hi);
      c_min = std::min(c_min, np.lo);
    }
    limit[i].plus = pp > 0.0 ? std::min(1.0, m * (c_max - low_i) / pp) : 1.0;
    limit[i].minus = pm < 0.0 ? std::min(1.0, m * (c_min - low_i) / pm) : 1.0;
    bound_lo_[i] = c_min;
    bound_hi_[i] = c_max;
  }
#pragma omp parallel for if (parallel) schedule(static)
  for (std::size_t i = 0; i < n; ++i) {
    const double rp = limit[i].plus, rm = limit[i].minus;
    double corr = 0.0;
    const bool calm = calm_[i] != 0;
    for (std::size_t k = offsets[i]; !calm && k < row_end_[i]; ++k) {
      const Limit& np = limit[partner[k]];
      const double a = anti[k];
      // Both limits, each applied to its part of a (one of them is 0): the sign of a follows
      // no pattern, and GCC made a branch of a select.
      const double a_plus = 0.5 * (a + std::abs(a));
      corr += std::min(rp, np.minus) * a_plus + std::min(rm, np.plus) * (a - a_plus);
    }
    // The limiter keeps C_i within its bounds up to the rounding of the products above (~1e-16
    // of |C^L_i|, which could still leave -1e-105 where C ~ 0); the clamp removes that.
    next_[i] = std::clamp(node[i].low + corr / node[i].m, bound_lo_[i], bound_hi_[i]);
  }
  c.swap(next_);
  return quiet;
}

// Backward Euler (M + tau L) C^{n+1} = M C^n with M = diag(m_i), L the pair Laplacian of a_ij:
// a symmetric M-matrix, so the exact solution is bounded by the old extrema for any tau. The
// result is then recomputed in flux form, C_i = C_i^n + (tau / m_i) sum_j a_ij (X_j - X_i) from
// the CG solution X, which makes the mass exchange antisymmetric whatever the solver residual;
// the remaining O(residual) excursions beyond the old extrema are clamped and their mass counted.
void Diffusion::implicit_step(const particles::FluidParticles& f, std::vector<double>& c,
                              std::size_t n, std::span<const std::size_t> offsets, double tau,
                              DiffusionStats& stats) {
  // Assembled row by row in compressed row-major form (columns sorted, duplicates merged: a
  // row may see two images of one particle in a short periodic domain); the storage is reused.
  auto& a = matrix_;
  a.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  a.reserve(static_cast<Eigen::Index>(offsets[n] + n));
  Eigen::VectorXd b(static_cast<Eigen::Index>(n)), x0(static_cast<Eigen::Index>(n));
  std::vector<std::pair<std::int32_t, double>> row;
  for (std::size_t i = 0; i < n; ++i) {
    row.clear();
    double diag = f.mass[i];
    for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) {
      if (weight_[k] == 0.0) continue;
      diag += tau * weight_[k];
      row.emplace_back(partner_[k], -tau * weight_[k]);
    }
    row.emplace_back(static_cast<std::int32_t>(i), diag);
    std::sort(row.begin(), row.end(), [](const auto& l, const auto& r) { return l.first < r.first; });
    a.startVec(static_cast<Eigen::Index>(i));
    for (std::size_t k = 0; k < row.size(); ++k) {
      double v = row[k].second;
      while (k + 1 < row.size() && row[k + 1].first == row[k].first) v += row[++k].second;
      a.insertBack(static_cast<Eigen::Index>(i), row[k].first) = v;
    }
    b[static_cast<Eigen::Index>(i)] = f.mass[i] * c[i];
    x0[static_cast<Eigen::Index>(i)] = c[i];
  }
  a.finalize();
  Eigen::ConjugateGradient<RowMatrix, Eigen::Lower | Eigen::Upper, Eigen::DiagonalPreconditioner<double>> cg;
  cg.setTolerance(s_.cg_tolerance);
  cg.setMaxIterations(s_.cg_max_iterations);
  cg.compute(a);
  const Eigen::VectorXd x = cg.solveWithGuess(b, x0);
  stats.cg_iterations = static_cast<int>(cg.iterations());
  stats.cg_residual = cg.error();
  if (cg.info() != Eigen::Success && !(cg.error() < 1e3 * s_.cg_tolerance))
    throw NumericalError("implicit pollutant diffusion: conjugate gradients did not converge (relative residual " +
                         std::to_string(cg.error()) + " after " + std::to_string(cg.iterations()) +
                         " iterations); set transport.stepping = \"explicit\"");
  const auto [lo_it, hi_it] = std::minmax_element(c.begin(), c.begin() + static_cast<std::ptrdiff_t>(n));
  const double lo = *lo_it, hi = *hi_it;
  next_.resize(n);
  double clamp = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[static_cast<Eigen::Index>(i)];
    double flux = 0.0;
    for (std::size_t k = offsets[i]; k < row_end_[i]; ++k) flux += weight_[k] * (x[partner_[k]] - xi);
    const double v = c[i] + tau * flux / f.mass[i];
    const double bounded = std::clamp(v, lo, hi);
    clamp += f.mass[i] / kWaterDensity * (bounded - v);
    next_[i] = bounded;
  }
  stats.clamp_mass += clamp;
  c.swap(next_);
}

DiffusionStats Diffusion::advance(particles::FluidParticles& f, std::size_t n,
                                  const DiffusivityField& d, std::span<const std::size_t> offsets,
                                  std::span<const std::int32_t> row_source, double dt,
                                  const CandidatePairs& pairs) {
  DiffusionStats stats;
  if (dt <= 0.0 || n == 0 || d.max_trace <= 0.0) return stats;
  if (s_.op == DiffusionOperator::kIsotropic && !d.isotropic)
    throw InputError("transport.operator = \"isotropic\" needs an isotropic D (D_L = D_T); "
                     "use \"tensor\" or \"auto\" for a flow-aligned tensor");
  const bool tensor = s_.dim == 2 && (s_.op == DiffusionOperator::kTensor ||
                                      (s_.op == DiffusionOperator::kAuto && !d.isotropic));
  if (s_.dim == 1)
    build_pairs<1, false>(f, n, d, offsets, row_source, pairs);
  else if (tensor)
    build_pairs<2, true>(f, n, d, offsets, row_source, pairs);
  else
    build_pairs<2, false>(f, n, d, offsets, row_source, pairs);
  const double max_sum = *std::max_element(row_sum_.begin(), row_sum_.end());
  if (!(max_sum > 0.0)) return stats;
  stats.tensor = tensor;
  stats.stable_dt = 1.0 / max_sum;
  const double steps = std::ceil(dt / (s_.safety * stats.stable_dt));
  stats.implicit = s_.stepping == DiffusionStepping::kImplicit ||
                   (s_.stepping == DiffusionStepping::kAuto && steps > s_.implicit_above);
  auto& c = conc_;
  c.assign(f.conc.begin(), f.conc.begin() + static_cast<std::ptrdiff_t>(n));
  // Explicit steps need at most a few million sub-steps; beyond that the run is hopeless.
  if (!stats.implicit && steps > 1e7)
    throw NumericalError("explicit pollutant diffusion would need " + std::to_string(steps) +
                         " sub-steps in one flow step; set transport.stepping = \"auto\" or \"implicit\"");
  // The first sub-step needs only the sums of build_pairs; the weights themselves only the
  // next ones and the implicit step.
  if (stats.implicit || steps > 1.0) {
    if (tensor)
      store_weights<true>(n, offsets);
    else
      store_weights<false>(n, offsets);
  }
  if (stats.implicit) {
    stats.substeps = 1;
    implicit_step(f, c, n, offsets, dt, stats);
  } else {
    stats.substeps = static_cast<int>(steps);
    const double tau = dt / stats.substeps;
    for (int k = 0; k < stats.substeps; ++k) {
      if (tensor) {
        stats.quiet_rows += static_cast<long>(explicit_tensor_step<2>(f, c, n, offsets, tau, k == 0));
        stats.limiter_rows += static_cast<long>(n);
      } else
        explicit_isotropic_step(c, n, offsets, tau, k == 0);
    }
  }
  std::copy(c.begin(), c.end(), f.conc.begin());
  if (!f.species_conc.empty()) {
    // The other species see the same pairs and weights (one set per flow step), each in its own
    // pass; the first sub-step's pair sums were formed with species 0, so their sub-steps all sum.
    if (!(stats.implicit || steps > 1.0)) {
      if (tensor)
        store_weights<true>(n, offsets);
      else
        store_weights<false>(n, offsets);
    }
    stats.species_clamp_mass.assign(f.species_conc.size(), 0.0);
    for (std::size_t s = 0; s < f.species_conc.size(); ++s)
      stats.species_clamp_mass[s] = diffuse_species(f, f.species_conc[s], n, offsets, dt, tensor, stats);
  }
  return stats;
}

double Diffusion::diffuse_species(const particles::FluidParticles& f, std::vector<double>& conc, std::size_t n,
                                  std::span<const std::size_t> offsets, double dt, bool tensor,
                                  const DiffusionStats& plan) {
  // A species absent from the water stays absent: nothing to exchange.
  if (std::all_of(conc.begin(), conc.begin() + static_cast<std::ptrdiff_t>(n), [](double v) { return v == 0.0; }))
    return 0.0;
  auto& c = conc_;
  c.assign(conc.begin(), conc.begin() + static_cast<std::ptrdiff_t>(n));
  DiffusionStats own;
  if (plan.implicit) {
    implicit_step(f, c, n, offsets, dt, own);
  } else {
    const double tau = dt / plan.substeps;
    for (int k = 0; k < plan.substeps; ++k) {
      if (tensor)
        explicit_tensor_step<2>(f, c, n, offsets, tau, false);
      else
        explicit_isotropic_step(c, n, offsets, tau, false);
    }
  }
  std::copy(c.begin(), c.end(), conc.begin());
  return own.clamp_mass;
}

}  // namespace sphflood::transport
