// Ensemble sampling: unit-cube points (Latin hypercube or Monte Carlo) from std::mt19937_64 and
// the inverse-CDF transforms to scene values, all written out so that a seed means the same
// members on every machine and standard library.
#include "sphflood/ensemble/sampling.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "sphflood/core/error.hpp"

namespace sphflood::ensemble {

namespace {

// A double in (0, 1) from the top 53 bits: (k + 0.5) / 2^53, never 0 or 1, so every inverse CDF
// stays finite.
double open_unit(std::mt19937_64& rng) { return (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53; }

// An integer uniform on [0, n) by rejection of the biased top of the 64-bit range.
std::uint64_t below(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t limit = ~std::uint64_t{0} - (~std::uint64_t{0} % n);
  for (;;) {
    const std::uint64_t x = rng();
    if (x < limit) return x % n;
  }
}

}  // namespace

std::vector<double> unit_samples(Sampling sampling, std::int64_t members, std::size_t dims, std::uint64_t seed) {
  const auto m = static_cast<std::size_t>(members);
  std::vector<double> u(m * dims);
  std::mt19937_64 rng(seed);
  if (sampling == Sampling::kMonteCarlo) {
    for (double& x : u) x = open_unit(rng);
    return u;
  }
  // Latin hypercube: dimension by dimension, a random stratum per member, a random point in it.
  std::vector<std::size_t> perm(m);
  for (std::size_t d = 0; d < dims; ++d) {
    for (std::size_t i = 0; i < m; ++i) perm[i] = i;
    for (std::size_t i = m; i > 1; --i) std::swap(perm[i - 1], perm[below(rng, i)]);  // Fisher-Yates
    for (std::size_t i = 0; i < m; ++i)
      u[i * dims + d] = (static_cast<double>(perm[i]) + open_unit(rng)) / static_cast<double>(m);
  }
  return u;
}

double normal_quantile(double u) {
  if (!(u > 0.0 && u < 1.0)) throw Error(ExitCode::kBadInput, "internal: normal quantile of " + std::to_string(u));
  // The upper half by symmetry: 1 - u is exact there (Sterbenz), and the lower tail's Phi has
  // full relative precision where the upper tail's 1 - tiny would not.
  if (u > 0.5) return -normal_quantile(1.0 - u);
  // Phi is increasing; halving [-40, 0] until no double lies between the ends.
  double lo = -40.0, hi = 0.0;
  for (int k = 0; k < 200 && hi - lo > 0.0; ++k) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    const double phi = 0.5 * std::erfc(-mid / std::numbers::sqrt2);
    (phi < u ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double transform(const VariedKey& v, double u) {
  const auto& p = v.params;
  double x = 0.0;
  switch (v.distribution) {
    case Distribution::kUniform: x = p[0] + (p[1] - p[0]) * u; break;
    case Distribution::kNormal: x = p[0] + p[1] * normal_quantile(u); break;
    case Distribution::kLognormal: x = p[0] * std::exp(p[1] * normal_quantile(u)); break;
    case Distribution::kChoice: {
      auto k = static_cast<std::size_t>(u * static_cast<double>(p.size()));
      if (k >= p.size()) k = p.size() - 1;
      x = p[k];
      break;
    }
  }
  return v.integer ? std::round(x) : x;
}

std::vector<MemberValues> sample_members(const EnsemblePlan& plan) {
  const std::size_t dims = plan.dimensions();
  const std::vector<double> u = unit_samples(plan.sampling, plan.members, dims, plan.seed);
  std::vector<MemberValues> out(static_cast<std::size_t>(plan.members));
  const auto triangles = plan.source_polygon.empty() ? std::vector<std::array<Vec2, 3>>{}
                                                     : triangulate(plan.source_polygon);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const double* row = u.data() + i * dims;
    for (std::size_t k = 0; k < plan.varied.size(); ++k) out[i].values.push_back(transform(plan.varied[k], row[k]));
    if (!plan.source_polygon.empty()) {
      out[i].source = polygon_point(triangles, row[plan.varied.size()], row[plan.varied.size() + 1]);
    } else if (plan.source_disc) {
      // Uniform over the disc's area: the radius by the square root of its CDF r^2 / R^2.
      const double r = plan.disc_radius * std::sqrt(row[plan.varied.size()]);
      const double theta = 2.0 * std::numbers::pi * row[plan.varied.size() + 1];
      out[i].source = plan.disc_centre + Vec2(r * std::cos(theta), r * std::sin(theta));
    }
  }
  return out;
}

std::string value_text(const VariedKey& v, double value) {
  char buf[40];
  if (v.integer)
    std::snprintf(buf, sizeof buf, "%.0f", value);
  else
    std::snprintf(buf, sizeof buf, "%.17g", value);
  return buf;
}

}  // namespace sphflood::ensemble
