// A still lake whose particles are disturbed as a failing solver would (one particle's depth
// raised, several particles piled onto one spot): the maximum-level envelope the forecast
// writes rises by a bounded amount, whatever the disturbance.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sphflood/io/envelopes.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using namespace sphflood;
using Kernel = kernels::CubicSpline2D;
using io::SurfaceEstimate;

constexpr double kDepth = 1.0;  // m, the lake
constexpr double kSpacing = 1.0;
constexpr int kSide = 21;       // particles per side; the disturbed one is the centre (10, 10)

struct Lake {
  std::vector<double> x, y, mass, rho, h, h0, u, v, conc, bed;
  io::ParticleFields fields() const { return {x, y, mass, rho, h, h0, u, v, conc, bed}; }
  std::size_t centre() const { return (kSide / 2) * kSide + kSide / 2; }
};

// A square lattice of 1 m depth on a flat bed; masses from the lattice sum, so the interior
// particles' SPH depth is the lake's (h = h0 = 1.2 dx).
Lake still_lake() {
  Lake l;
  const double mass = kWaterDensity * kDepth * kSpacing * kSpacing / kernels::lattice_sum<2>(1.2);
  for (int r = 0; r < kSide; ++r)
    for (int c = 0; c < kSide; ++c) {
      l.x.push_back((c + 0.5) * kSpacing);
      l.y.push_back((r + 0.5) * kSpacing);
      l.mass.push_back(mass);
      l.rho.push_back(kWaterDensity * kDepth);
      l.h.push_back(1.2 * kSpacing);
      l.h0.push_back(1.2 * kSpacing);
      for (auto* v : {&l.u, &l.v, &l.conc, &l.bed}) v->push_back(0.0);
    }
  return l;
}

// The solver's smoothing length for a depth d: h = h0 sqrt(d0 / d), at least h0 / 2
// (swe/density.cpp, SweParameters::h_floor).
void set_depth(Lake& l, std::size_t j, double d) {
  l.rho[j] = kWaterDensity * d;
  l.h[j] = l.h0[j] * std::max(std::sqrt(kDepth / d), 0.5);
}

// A 0.25 m grid over the lake's middle 8 x 8 m (away from its edges, where the lattice sum
// falls short); bed 0.
terrain::GeoReference middle_grid() {
  terrain::GeoReference g;
  g.width = g.height = 32;
  g.geotransform = {6.5, 0.25, 0.0, 14.5, 0.0, -0.25};
  return g;
}

// The largest maximum-level envelope minus the lake's own level after sampling `lake` once,
// through the forecast's path (GridSampler, then Envelopes).
double overshoot(const Lake& lake, SurfaceEstimate e) {
  const auto g = middle_grid();
  const std::vector<double> bed(static_cast<std::size_t>(g.width) * g.height, 0.0);
  io::GridSampler sampler(g, bed, 0.001, e);
  io::Envelopes envelopes(sampler.size(), bed, {});
  sampler.sample(lake.fields());
  envelopes.update(sampler, 0.0);
  double worst = -1e300;
  for (double d : envelopes.max_depth()) worst = std::max(worst, d - kDepth);  // level = 0 + depth
  return worst;
}

// The largest share V_k W(|p - x_k|, h0) / sum_i V_i W(|p - x_i|, h0) that the particles `group`
// take of the Shepard weight at a pixel of the undisturbed lake, and the smallest weight the
// others leave there.
struct Shares {
  double largest = 0.0, others_min = 1e300;
};
Shares shares(const Lake& lake, const std::vector<std::size_t>& group) {
  const auto g = middle_grid();
  Shares s;
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      const Vec2 p = g.cell_centre_local(c, r);
      double all = 0.0, in_group = 0.0;
      for (std::size_t k = 0; k < lake.x.size(); ++k) {
        const double w = lake.mass[k] / lake.rho[k] * Kernel::value(std::hypot(p.x() - lake.x[k], p.y() - lake.y[k]), lake.h0[k]);
        all += w;
        if (std::find(group.begin(), group.end(), k) != group.end()) in_group += w;
      }
      s.largest = std::max(s.largest, in_group / all);
      s.others_min = std::min(s.others_min, all - in_group);
    }
  return s;
}

constexpr SurfaceEstimate kRobust[] = {SurfaceEstimate::kShepardClampedH, SurfaceEstimate::kShepardReferenceH};

TEST(EnvelopeSpike, UndisturbedLakeIsFlat) {
  for (const auto e : {SurfaceEstimate::kShepard, SurfaceEstimate::kShepardClampedH, SurfaceEstimate::kShepardReferenceH})
    EXPECT_NEAR(overshoot(still_lake(), e), 0.0, 1e-3 * kDepth);  // the lattice sum's interior error
}

// One particle's depth raised by X: on a flat bed its Shepard terms are V_j (b_j + d_j) W =
// m_j W / rho_w, which does not grow with d_j, and V_j W, which shrinks, so with a support that
// cannot shrink (H_j >= h0_j) the surface is at most D / (1 - w) with w the particle's largest
// share of the weight (0.32 here): an overshoot below w / (1 - w) D = 0.46 D for any X. With
// H_j = h_j its kernel narrows as h_j = h0 sqrt(D / d_j), down to the solver's floor h0 / 2,
// and its m_j W(0, H_j) grows fourfold.
TEST(EnvelopeSpike, OneRaisedParticleLiftsTheRobustEnvelopesByABoundedAmount) {
  const Lake base = still_lake();
  const double w = shares(base, {base.centre()}).largest;
  ASSERT_GT(w, 0.2);
  ASSERT_LT(w, 0.4);
  const double bound = w / (1.0 - w) * kDepth;
  for (double raised : {1.0, 10.0, 100.0, 1000.0}) {
    Lake lake = base;
    set_depth(lake, lake.centre(), kDepth + raised);
    for (const auto e : kRobust) EXPECT_LE(overshoot(lake, e), bound + 1e-3 * kDepth) << "X = " << raised;
    std::printf("raised by %6g m: overshoot %.4g m (shepard), %.4g m (default h0), bound %.4g m\n", raised,
                overshoot(lake, SurfaceEstimate::kShepard), overshoot(lake, io::kDefaultSurfaceEstimate), bound);
  }
  // H = min(h, 2 h0) follows the narrowed kernel: a 1000 m raise lifts it by more than the lake's depth.
  Lake lake = base;
  set_depth(lake, lake.centre(), kDepth + 1000.0);
  EXPECT_GT(overshoot(lake, SurfaceEstimate::kShepard), kDepth);
}

// n particles piled onto the centre particle's spot (their SPH depth then n + 1 times as
// large, or more): each adds m W(r, H) / rho_w <= D V0 W(0, h0) to the Shepard numerator when
// H >= h0, and the others keep a weight A >= A_min there, so the surface rises by at most
// (n + 1) D V0 W(0, h0) / A_min: the piled water's own height, never more, however dense the pile.
TEST(EnvelopeSpike, PiledParticlesLiftTheRobustEnvelopesByTheirOwnWaterAtMost) {
  const Lake base = still_lake();
  const std::size_t c = base.centre();
  const std::vector<std::size_t> pile = {c, c - 1, c + 1, c - kSide, c + kSide};
  const double own = base.mass[c] / kWaterDensity * Kernel::value(0.0, base.h0[c]);  // D V0 W(0, h0)
  const double bound = static_cast<double>(pile.size()) * own / shares(base, pile).others_min;
  Lake lake = base;
  for (const std::size_t k : pile) {
    lake.x[k] = lake.x[c];
    lake.y[k] = lake.y[c];
  }
  // Their depth as the SPH sum at the pile (the five at r = 0 and the lattice around), at h0
  // and at the floor-limited narrow h a failing solver may reach.
  for (double narrowing : {1.0, 0.3}) {
    double d = 0.0;
    for (std::size_t k = 0; k < lake.x.size(); ++k)
      d += lake.mass[k] / kWaterDensity *
           Kernel::value(std::hypot(lake.x[k] - lake.x[c], lake.y[k] - lake.y[c]), narrowing * lake.h0[c]);
    for (const std::size_t k : pile) set_depth(lake, k, d);
    for (const auto e : kRobust) EXPECT_LE(overshoot(lake, e), bound) << "pile depth " << d;
    std::printf("pile of %zu, depth %.4g m: overshoot %.4g m (shepard), %.4g m (default h0), bound %.4g m\n", pile.size(),
                d, overshoot(lake, SurfaceEstimate::kShepard), overshoot(lake, SurfaceEstimate::kShepardClampedH),
                bound);
  }
}

}  // namespace
