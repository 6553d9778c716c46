// The operators on their own: flux-corrected tensor diffusion and backward Euler, on a lattice.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/neighbors/cell_grid.hpp"
#include "sphflood/neighbors/neighbor_list.hpp"
#include "sphflood/transport/diffusion.hpp"

namespace {

using namespace sphflood;

// n x n particles of spacing 1 m (optionally jittered), depth 1 m, with neighbour lists.
struct Lattice {
  particles::FluidParticles f;
  neighbors::CellGrid grid;
  neighbors::NeighborList list;
  std::vector<std::int32_t> source;
  // The candidates within either support, as the flow solver's force pass hands them over.
  std::vector<std::uint32_t> within, within_count;
  std::vector<double> within_grad;  // 0.5 (W'(r, h_i) + W'(r, h_j)) / r

  Lattice(int n, double jitter, double (*c0)(double, double)) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u(-jitter, jitter);
    const double s = kernels::lattice_sum<2>(1.2);
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        const double x = a + 0.5 + u(rng), y = b + 0.5 + u(rng);
        f.add(x, y, kWaterDensity / s, kWaterDensity, 1.2, c0(x, y));
      }
    for (std::size_t i = 0; i < f.size(); ++i) f.rho[i] = f.rho0[i], f.h[i] = f.h0[i];
    grid.build(f.x, f.y, f.h, 2);
    list.build(grid, neighbors::NeighborCriterion::kSymmetric);
    source.resize(f.size());
    for (std::size_t i = 0; i < f.size(); ++i) source[i] = static_cast<std::int32_t>(i);
    const auto offsets = list.offsets();
    const auto pairs = list.indices();
    within.assign(offsets[f.size()], 0);
    within_grad.assign(offsets[f.size()], 0.0);
    within_count.assign(f.size(), 0);
    using K = kernels::CubicSpline<2>;
    for (std::size_t i = 0; i < f.size(); ++i)
      for (std::size_t o = offsets[i]; o < offsets[i + 1]; ++o) {
        const std::size_t j = pairs[o];
        const double dx = f.x[i] - f.x[j], dy = f.y[i] - f.y[j], r2 = dx * dx + dy * dy;
        const double h = std::max(f.h[i], f.h[j]);
        if (!(r2 > 0.0 && r2 < 4.0 * h * h)) continue;
        const double r = std::sqrt(r2);
        within_grad[offsets[i] + within_count[i]] = 0.5 * (K::derivative(r, f.h[i]) + K::derivative(r, f.h[j])) / r;
        within[offsets[i] + within_count[i]++] = static_cast<std::uint32_t>(j);
      }
  }
  transport::DiffusionStats advance(transport::Diffusion& d, const transport::DiffusivityField& k, double dt) {
    return d.advance(f, f.size(), k, list.offsets(), source, dt, {within, within_count, within_grad});
  }
  double mass() const {
    double m = 0.0;
    for (std::size_t i = 0; i < f.size(); ++i) m += f.mass[i] * f.conc[i];
    return m;
  }
};

// The same tensor at every particle: D_L along direction theta, D_T across.
transport::DiffusivityField uniform_tensor(std::size_t n, double d_long, double d_trans, double theta) {
  transport::DiffusivityField k;
  const double c = std::cos(theta), s = std::sin(theta);
  k.xx.assign(n, d_long * c * c + d_trans * s * s);
  k.xy.assign(n, (d_long - d_trans) * c * s);
  k.yy.assign(n, d_long * s * s + d_trans * c * c);
  k.isotropic = d_long == d_trans;
  k.max_trace = d_long + d_trans;
  return k;
}

double gaussian(double x, double y) {
  const double r2 = (x - 30.0) * (x - 30.0) + (y - 30.0) * (y - 30.0);
  return std::exp(-r2 / (2.0 * 9.0));
}
double square(double x, double y) { return std::abs(x - 20.0) < 6.0 && std::abs(y - 20.0) < 6.0 ? 1.0 : 0.0; }

// Effective diffusion tensor from the growth of the second moments of C about its centroid:
// d/dt <(x - x_c)(x - x_c)^T> = 2 D for a constant D in free space.
std::array<double, 3> second_moments(const Lattice& l) {
  double m = 0, mx = 0, my = 0;
  for (std::size_t i = 0; i < l.f.size(); ++i) {
    const double w = l.f.mass[i] * l.f.conc[i];
    m += w, mx += w * l.f.x[i], my += w * l.f.y[i];
  }
  mx /= m, my /= m;
  std::array<double, 3> s{0, 0, 0};
  for (std::size_t i = 0; i < l.f.size(); ++i) {
    const double w = l.f.mass[i] * l.f.conc[i], dx = l.f.x[i] - mx, dy = l.f.y[i] - my;
    s[0] += w * dx * dx, s[1] += w * dx * dy, s[2] += w * dy * dy;
  }
  for (double& v : s) v /= m;
  return s;
}

TEST(TensorDiffusion, StrongAnisotropyIsMonotoneAndConservative) {
  // D_L / D_T = 100 at 30 degrees to the lattice on jittered particles: the Espanol-Revenga
  // weights alone go negative here (formulation §7.3); the limited scheme may not.
  Lattice l(40, 0.2, square);
  const auto k = uniform_tensor(l.f.size(), 10.0, 0.1, std::numbers::pi / 6.0);
  transport::DiffusionSettings s;
  s.op = transport::DiffusionOperator::kTensor;
  s.stepping = transport::DiffusionStepping::kExplicit;
  transport::Diffusion d(s);
  const double m0 = l.mass();
  int substeps = 0;
  for (int step = 0; step < 20; ++step) {
    const auto stats = l.advance(d, k, 0.2);
    substeps += stats.substeps;
    EXPECT_TRUE(stats.tensor);
    const auto [lo, hi] = std::minmax_element(l.f.conc.begin(), l.f.conc.end());
    ASSERT_GE(*lo, 0.0) << "step " << step;
    ASSERT_LE(*hi, 1.0) << "step " << step;
  }
  EXPECT_GT(substeps, 20);
  EXPECT_NEAR(l.mass(), m0, 1e-13 * m0);
  // It spread along the principal direction: the second moment grew far more along e than across.
  const auto mom = second_moments(l);
  const double c = std::cos(std::numbers::pi / 6.0), sn = std::sin(std::numbers::pi / 6.0);
  const double along = c * c * mom[0] + 2 * c * sn * mom[1] + sn * sn * mom[2];
  const double across = sn * sn * mom[0] - 2 * c * sn * mom[1] + c * c * mom[2];
  EXPECT_GT(along, 3.0 * across);
}

TEST(TensorDiffusion, EffectiveTensorMatchesTheRequestedOne) {
  // A smooth Gaussian (sigma 3 m, h = 1.2 m) on a regular lattice, D_L = 10, D_T = 1 along 30
  // degrees, t = 2 s: measured from the moment growth. The clipped low-order weights alone give
  // D_T ~ 2.1 here (formulation §7.3); the flux correction must bring it back near 1.
  // Measured: D_L 9.82, D_T 0.982 before the gradient correction M_i, 9.999 and 1.000 with it
  // (both angles); the bounds are ~5x the corrected errors and exclude the uncorrected ones.
  for (double theta : {0.0, std::numbers::pi / 6.0}) {
    Lattice l(60, 0.0, gaussian);
    const auto k = uniform_tensor(l.f.size(), 10.0, 1.0, theta);
    transport::DiffusionSettings s;
    s.op = transport::DiffusionOperator::kTensor;
    s.stepping = transport::DiffusionStepping::kExplicit;
    transport::Diffusion d(s);
    const auto m0 = second_moments(l);
    const double t = 2.0;
    for (int step = 0; step < 20; ++step) l.advance(d, k, t / 20);
    const auto m1 = second_moments(l);
    const double dxx = (m1[0] - m0[0]) / (2 * t), dxy = (m1[1] - m0[1]) / (2 * t), dyy = (m1[2] - m0[2]) / (2 * t);
    const double c = std::cos(theta), sn = std::sin(theta);
    const double d_long = c * c * dxx + 2 * c * sn * dxy + sn * sn * dyy;
    const double d_trans = sn * sn * dxx - 2 * c * sn * dxy + c * c * dyy;
    std::printf("theta %.2f: effective D_L %.3f (10), D_T %.3f (1)\n", theta, d_long, d_trans);
    EXPECT_NEAR(d_long, 10.0, 0.05) << theta;
    EXPECT_NEAR(d_trans, 1.0, 0.01) << theta;
  }
}

TEST(ImplicitDiffusion, StiffStepStaysBoundedAndConservative) {
  // dt = ~1000 explicit bounds in one backward-Euler step.
  Lattice l(30, 0.2, square);
  const auto k = uniform_tensor(l.f.size(), 50.0, 50.0, 0.0);
  transport::DiffusionSettings s;
  transport::Diffusion d(s);  // auto: implicit beyond 50 sub-steps
  const double m0 = l.mass();
  const auto stats = l.advance(d, k, 5.0);
  EXPECT_TRUE(stats.implicit);
  EXPECT_GT(5.0 / stats.stable_dt, 500.0);
  EXPECT_GT(stats.cg_iterations, 0);
  EXPECT_LT(stats.cg_residual, 1e-11);
  const auto [lo, hi] = std::minmax_element(l.f.conc.begin(), l.f.conc.end());
  EXPECT_GE(*lo, 0.0);
  EXPECT_LE(*hi, 1.0);
  EXPECT_LT(*hi - *lo, 0.5);  // strongly mixed after D t / L^2 ~ 0.3
  EXPECT_NEAR(l.mass() + stats.clamp_mass * kWaterDensity, m0, 1e-12 * m0);
  EXPECT_LT(std::abs(stats.clamp_mass) * kWaterDensity, 1e-12 * m0);
}

TEST(ImplicitDiffusion, AgreesWithExplicitAtSmallSteps) {
  // Backward Euler is first order in time: with 40 steps of ~2 explicit bounds each the two
  // solutions differ by O(dt); the bound 0.015 is 2x the measured 0.0075 difference.
  Lattice a(30, 0.2, square), b(30, 0.2, square);
  const auto k = uniform_tensor(a.f.size(), 5.0, 5.0, 0.0);
  transport::DiffusionSettings se, si;
  se.stepping = transport::DiffusionStepping::kExplicit;
  si.stepping = transport::DiffusionStepping::kImplicit;
  transport::Diffusion de(se), di(si);
  for (int step = 0; step < 40; ++step) {
    a.advance(de, k, 0.05);
    b.advance(di, k, 0.05);
  }
  double worst = 0.0;
  for (std::size_t i = 0; i < a.f.size(); ++i) worst = std::max(worst, std::abs(a.f.conc[i] - b.f.conc[i]));
  std::printf("explicit vs implicit, max |dC| %.4f\n", worst);
  EXPECT_LT(worst, 0.015);
  EXPECT_GT(worst, 0.0);
}

// A flow step cut into sub-steps is those sub-steps taken one call at a time, to the last bit:
// the first sub-step works from the second pass's sums, the later ones from the stored
// normalised weights (which must be those same weights), for both operators.
TEST(Diffusion, SubStepsAreSingleStepsOfTheSameLength) {
  for (const bool tensor : {false, true}) {
    Lattice a(24, 0.2, square), b(24, 0.2, square);
    const auto k = tensor ? uniform_tensor(a.f.size(), 10.0, 1.0, 0.5) : uniform_tensor(a.f.size(), 5.0, 5.0, 0.0);
    transport::DiffusionSettings s;
    s.op = tensor ? transport::DiffusionOperator::kTensor : transport::DiffusionOperator::kIsotropic;
    s.stepping = transport::DiffusionStepping::kExplicit;
    transport::Diffusion da(s), db(s);
    // The positivity bound depends on the pairs and D only; 2.5 bounds make 3 sub-steps, each
    // of which is one sub-step on its own.
    Lattice probe(24, 0.2, square);
    const double bound = s.safety * probe.advance(da, k, 1e-6).stable_dt;
    const double dt = 2.5 * bound;
    const auto whole = a.advance(da, k, dt);
    ASSERT_EQ(whole.substeps, 3) << tensor;
    for (int part = 0; part < 3; ++part) ASSERT_EQ(b.advance(db, k, dt / 3).substeps, 1) << tensor;
    std::size_t differ = 0;
    for (std::size_t i = 0; i < a.f.size(); ++i) differ += a.f.conc[i] != b.f.conc[i];
    EXPECT_EQ(differ, 0u) << (tensor ? "tensor" : "isotropic");
  }
}

// The limiter skips a particle whose partners and partners' partners all carry its own C (its
// update is then exactly C_i), and no other: the skipped count is the test's own count of such
// particles from the candidate lists, and the particles next to the front that are uniform
// themselves (one ring out) are not skipped and do change. Skipping on the particle's own ring
// alone would freeze those (checked: it counts 780 instead of 660 here, and none of them moves).
TEST(TensorDiffusion, LimiterSkipsExactlyTheQuietParticles) {
  const auto step = [](double x, double) { return x < 12.0 ? 1.0 : 0.0; };
  Lattice l(30, 0.2, step), probe(30, 0.2, step);
  const std::size_t n = l.f.size();
  const auto k = uniform_tensor(n, 10.0, 1.0, 0.5);
  transport::DiffusionSettings s;
  s.op = transport::DiffusionOperator::kTensor;
  s.stepping = transport::DiffusionStepping::kExplicit;
  transport::Diffusion d(s);
  const double dt = 0.5 * s.safety * probe.advance(d, k, 1e-6).stable_dt;  // one sub-step
  std::vector<bool> varies(n, false), quiet(n, false);
  const auto offsets = l.list.offsets();
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t c = 0; c < l.within_count[i]; ++c)
      if (l.f.conc[l.within[offsets[i] + c]] != l.f.conc[i]) varies[i] = true;
  std::size_t expected = 0;
  for (std::size_t i = 0; i < n; ++i) {
    bool q = !varies[i];
    for (std::size_t c = 0; q && c < l.within_count[i]; ++c) q = !varies[l.within[offsets[i] + c]];
    quiet[i] = q;
    expected += q;
  }
  ASSERT_GT(expected, 0u);
  ASSERT_LT(expected, n);
  const std::vector<double> c0 = l.f.conc;
  const auto stats = l.advance(d, k, dt);
  ASSERT_EQ(stats.substeps, 1);
  EXPECT_EQ(stats.limiter_rows, static_cast<long>(n));
  EXPECT_EQ(stats.quiet_rows, static_cast<long>(expected));
  std::size_t moved_ring = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (quiet[i]) {
      EXPECT_EQ(l.f.conc[i], c0[i]) << i;
    }
    if (!varies[i] && !quiet[i] && l.f.conc[i] != c0[i]) ++moved_ring;
  }
  EXPECT_GT(moved_ring, 0u);
}

// Backward Euler over a step far below the positivity bound is one explicit step to first
// order: (M + tau L)^-1 M C = C - tau M^-1 L C + O(tau^2), so the two changes of C differ by
// O(tau) of their size. Measured at tau = 1e-3 bounds: 7.3e-4 of the largest change (7.3e-5 at
// 1e-4 bounds, so it is that term); the bound is 2e-3. The implicit system built from the
// weights before their normalisation gave 0.19.
TEST(ImplicitDiffusion, TinyStepIsTheExplicitStep) {
  Lattice a(24, 0.2, square), b(24, 0.2, square);
  const std::vector<double> c0 = a.f.conc;
  const auto k = uniform_tensor(a.f.size(), 5.0, 5.0, 0.0);
  transport::DiffusionSettings se, si;
  se.stepping = transport::DiffusionStepping::kExplicit;
  si.stepping = transport::DiffusionStepping::kImplicit;
  transport::Diffusion de(se), di(si);
  Lattice probe(24, 0.2, square);
  const double dt = 1e-3 * se.safety * probe.advance(de, k, 1e-6).stable_dt;
  ASSERT_EQ(a.advance(de, k, dt).substeps, 1);
  ASSERT_TRUE(b.advance(di, k, dt).implicit);
  double largest = 0.0, worst = 0.0;
  for (std::size_t i = 0; i < a.f.size(); ++i) {
    largest = std::max(largest, std::abs(a.f.conc[i] - c0[i]));
    worst = std::max(worst, std::abs(a.f.conc[i] - b.f.conc[i]));
  }
  std::printf("implicit vs explicit change at 1e-3 bounds: %.2e of the largest change\n", worst / largest);
  ASSERT_GT(largest, 0.0);
  EXPECT_LT(worst, 2e-3 * largest);
}

TEST(TensorDiffusion, IsotropicOperatorRefusesAnisotropicD) {
  Lattice l(10, 0.0, square);
  const auto k = uniform_tensor(l.f.size(), 10.0, 1.0, 0.3);
  transport::DiffusionSettings s;
  s.op = transport::DiffusionOperator::kIsotropic;
  transport::Diffusion d(s);
  EXPECT_THROW(l.advance(d, k, 0.1), InputError);
}

// Candidate lists that do not cover the rows (a caller that forgot keep_within, or lists of an
// older step) are refused rather than read past their end.
TEST(TensorDiffusion, ShortCandidateListsAreRefused) {
  Lattice l(8, 0.0, gaussian);
  const auto k = uniform_tensor(l.f.size(), 10.0, 1.0, 0.4);
  transport::Diffusion d{transport::DiffusionSettings{}};
  const auto advance = [&](const transport::CandidatePairs& pairs) {
    return d.advance(l.f, l.f.size(), k, l.list.offsets(), l.source, 0.1, pairs);
  };
  EXPECT_THROW(advance({}), NumericalError);
  const std::vector<std::uint32_t> short_count(l.f.size() - 1, 0);
  EXPECT_THROW(advance({l.within, short_count, l.within_grad}), NumericalError);
  const std::vector<double> short_grad(l.within_grad.begin(), l.within_grad.end() - 1);
  EXPECT_THROW(advance({l.within, l.within_count, short_grad}), NumericalError);
  EXPECT_NO_THROW(l.advance(d, k, 0.1));
}

TEST(Diffusivity, ElderTensorAlignsWithTheFlow) {
  particles::FluidParticles f;
  f.add(0, 0, 1, 1000, 1);
  f.add(1, 0, 1, 1000, 1);
  f.u_full = {0.6, 0.0};
  f.v_full = {0.8, 1e-9};  // |v| = 1 m/s; the second particle is below velocity_epsilon
  f.depth = {2.0, 2.0};
  f.manning = {0.03, 0.03};
  f.bed_dx = {0.003, 0.003};
  f.bed_dy = {0.004, 0.004};
  transport::DiffusivityParameters p;
  p.model = transport::DiffusivityModel::kElder;
  p.background = 0.01;
  transport::DiffusivityField k;
  transport::evaluate_diffusivity(p, f, 2, 2, k);
  const double u_star = std::sqrt(kGravity) * 0.03 * 1.0 / std::pow(2.0, 1.0 / 6.0);
  const double dl = 5.93 * u_star * 2.0 + 0.01, dt = 0.6 * u_star * 2.0 + 0.01;
  // Along e = (0.6, 0.8): e.D.e = D_L; across: D_T.
  EXPECT_NEAR(0.36 * k.xx[0] + 2 * 0.48 * k.xy[0] + 0.64 * k.yy[0], dl, 1e-12);
  EXPECT_NEAR(0.64 * k.xx[0] - 2 * 0.48 * k.xy[0] + 0.36 * k.yy[0], dt, 1e-12);
  EXPECT_FALSE(k.isotropic);
  // Zero-velocity limit: isotropic D_T (with Manning u* -> 0 only the background is left).
  EXPECT_NEAR(k.xx[1], 0.6 * (u_star * 1e-9) * 2.0 + 0.01, 1e-15);
  EXPECT_EQ(k.xy[1], 0.0);
  EXPECT_EQ(k.xx[1], k.yy[1]);
  // Slope u* = sqrt(g d S), S = 0.005.
  p.shear = transport::ShearVelocity::kSlope;
  transport::evaluate_diffusivity(p, f, 2, 2, k);
  const double u_slope = std::sqrt(kGravity * 2.0 * 0.005);
  EXPECT_NEAR(k.xx[1], 0.6 * u_slope * 2.0 + 0.01, 1e-12);
  EXPECT_NEAR(k.xx[0] + k.yy[0], (5.93 + 0.6) * u_slope * 2.0 + 0.02, 1e-12);
}

}  // namespace
