// Pollutant diffusion, the pair set-up: the pair coefficients of one flow step from the pairs
// the force pass kept (swe::SupportPairs) [formulation §7.2-7.3].
#include <algorithm>
#include <cmath>

#include "pair_sums.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/swe/pair_loop.hpp"
#include "sphflood/transport/diffusion.hpp"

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

// The segment of row i in the pair arrays (slots offsets[i] ..).
struct PairSlots {
  std::int32_t* partner;
  double* weight;
  double* aniso;
  double* gdx;
  double* gdy;
};

// Each candidate's flux partner: p = row_source[j] when it carries flux to i (p >= 0, p != i),
// else i itself (a wall ghost, or i's own periodic image); and its row record, copied whole
// (one 64-byte load and store each). A fluid row is its own flux source; rows beyond row_source carry none.
template <typename Row>
void flux_partners(std::size_t i, std::size_t n, std::size_t count, const std::uint32_t* __restrict near,
                   const Row* __restrict row, std::span<const std::int32_t> row_source, Row* __restrict rc,
                   std::int32_t* __restrict partner_i) {
  const std::size_t n_source = row_source.size();
  const std::int32_t* __restrict source = row_source.data();
  for (std::size_t c = 0; c < count; ++c) {
    const std::size_t j = near[c];
    rc[c] = row[j];
    const std::int32_t p = j < n ? static_cast<std::int32_t>(j) : j < n_source ? source[j] : -1;
    const bool flux = (p >= 0) & (static_cast<std::size_t>(p) != i);
    partner_i[c] = flux ? p : static_cast<std::int32_t>(i);
  }
}

// The pair terms of row i that do not need N_j, in a loop GCC vectorises (it transposes the
// copied records): F_ij, the terms of N_i and B_i, the isotropic weight before normalisation,
// and (tensor) the clipped rank-one weight b_ij and grad_bar W_ij = g_ij x_ij. A candidate
// without flux gets zero weights and gradient (every read stays in range and adds 0).
template <int Dim, bool Tensor, typename Row>
void pair_terms(std::size_t i, const Row& ri, std::size_t count, bool harmonic, const double* __restrict grad,
                FluxScratch<Row>& w, const PairSlots& slots) {
  const double xi = ri.x, yi = ri.y, hi = ri.h;
  const double vi = ri.volume, rdi = ri.rd;
  const Row* __restrict rc = w.rows.data();
  const std::int32_t* __restrict partner_i = slots.partner;
  double* __restrict sn = w.sn.data();
  double* __restrict sxx = w.sxx.data();
  double* __restrict sxy = w.sxy.data();
  double* __restrict syy = w.syy.data();
  double* __restrict weight_i = slots.weight;
  double* __restrict aniso_i = slots.aniso;
  double* __restrict gdx_i = slots.gdx;
  double* __restrict gdy_i = slots.gdy;
  const double kxx_i = ri.kxx, kxy_i = ri.kxy, kyy_i = ri.kyy;
  // The tensor operator's isotropic part always takes the arithmetic mean; known at compile
  // time, so that its loop carries no harmonic quotient (with it GCC did not vectorise the loop).
  const bool harmonic_mean = !Tensor && harmonic;
  // The arrays are disjoint (scratch and this row's segments of the pair arrays), which
  // GCC would otherwise check at run time with more tests than it allows.
#pragma GCC ivdep
  for (std::size_t c = 0; c < count; ++c) {
    const Row& rj = rc[c];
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
    const double kij = !harmonic_mean ? rd_sum : (rd_sum > 0.0 ? harm : 0.0);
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
}

}  // namespace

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
void Diffusion::build_pairs(const particles::FluidParticles& f, std::size_t n, const DiffusivityField& d,
                            std::span<const std::size_t> offsets, std::span<const std::int32_t> row_source,
                            const CandidatePairs& pairs) {
  fit_pair_arrays<Tensor>(n, f.size(), offsets[n]);
  set_up_rows<Dim, Tensor>(f, n, d, row_source);
  first_pass<Dim, Tensor>(n, offsets, row_source, pairs);
  second_pass<Tensor>(f, n, offsets);
}

// Every array of the pair set-up sized for n fluid rows, `rows` rows and `entries` slots.
template <bool Tensor>
void Diffusion::fit_pair_arrays(std::size_t n, std::size_t rows, std::size_t entries) {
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
template <int Dim, bool Tensor>
void Diffusion::set_up_rows(const particles::FluidParticles& f, std::size_t n, const DiffusivityField& d,
                            std::span<const std::int32_t> row_source) {
  const std::size_t rows = f.size();
  const bool parallel = n > swe::kParallelMin;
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
}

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
template <int Dim, bool Tensor>
void Diffusion::first_pass(std::size_t n, std::span<const std::size_t> offsets,
                           std::span<const std::int32_t> row_source, const CandidatePairs& pairs) {
  const std::size_t entries = offsets[n];
  if (pairs.count.size() < n || pairs.index.size() < entries || pairs.gradient.size() < entries)
    throw NumericalError("diffusion: the shared candidate lists do not match the neighbour lists");
  const bool harmonic = s_.mean == PairMean::kHarmonic && !Tensor;
  const RowData* row = row_data_.data();
  swe::for_each_row<FluxScratch<RowData>>(n, [&](std::size_t i, FluxScratch<RowData>& w) {
    // Candidate c of row i has slot o + c; the three loops: partners and records, pair terms,
    // row sums in candidate order.
    const std::size_t count = pairs.count[i], o = offsets[i];
    w.fit(offsets[i + 1] - o);
    const PairSlots slots{partner_.data() + o, weight_.data() + o, aniso_.data() + o, gdx_.data() + o,
                          gdy_.data() + o};
    flux_partners(i, n, count, pairs.index.data() + o, row, row_source, w.rows.data(), slots.partner);
    pair_terms<Dim, Tensor>(i, row[i], count, harmonic, pairs.gradient.data() + o, w, slots);
    row_end_[i] = o + count;
    row_factors<Dim, Tensor>(i, count, w.sn.data(), w.sxx.data(), w.sxy.data(), w.syy.data());
  });
}

// Row i's lattice factors from its pair terms, summed in candidate order: 1 / N_i (capped) and
// (tensor) the gradient correction M_i = B_i^-1 / beta_i, or I where B_i is truncated or
// ill-conditioned.
template <int Dim, bool Tensor>
void Diffusion::row_factors(std::size_t i, std::size_t count, const double* sn, const double* sxx,
                            const double* sxy, const double* syy) {
  double sum = 0.0, bxx = 0.0, bxy = 0.0, byy = 0.0;
  for (std::size_t c = 0; c < count; ++c) {
    sum += sn[c];
    if constexpr (Tensor) {
      bxx += sxx[c];
      bxy += sxy[c];
      byy += syy[c];
    }
  }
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
}

// Pass 2: the normalisation of the isotropic part, which needs N_j of the neighbours. The
// sums of the first sub-step need no tau and are formed here with the final weights, by the
// sub-step's own add_pair (so the bits are the same): the sub-step then skips that pass over
// the pairs.
template <bool Tensor>
void Diffusion::second_pass(const particles::FluidParticles& f, std::size_t n, std::span<const std::size_t> offsets) {
  const std::int32_t* __restrict partner = partner_.data();
  const double* __restrict weight = weight_.data();
  const double* __restrict aniso = aniso_.data();
  const double* __restrict gdx = gdx_.data();
  const double* __restrict gdy = gdy_.data();
  const Node* __restrict node = node_.data();
#pragma omp parallel for if (n > swe::kParallelMin) schedule(static)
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

template void Diffusion::build_pairs<1, false>(const particles::FluidParticles&, std::size_t, const DiffusivityField&,
                                               std::span<const std::size_t>, std::span<const std::int32_t>,
                                               const CandidatePairs&);
template void Diffusion::build_pairs<2, false>(const particles::FluidParticles&, std::size_t, const DiffusivityField&,
                                               std::span<const std::size_t>, std::span<const std::int32_t>,
                                               const CandidatePairs&);
template void Diffusion::build_pairs<2, true>(const particles::FluidParticles&, std::size_t, const DiffusivityField&,
                                              std::span<const std::size_t>, std::span<const std::int32_t>,
                                              const CandidatePairs&);
template void Diffusion::store_weights<false>(std::size_t, std::span<const std::size_t>);
template void Diffusion::store_weights<true>(std::size_t, std::span<const std::size_t>);

}  // namespace sphflood::transport
