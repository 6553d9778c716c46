// Ensemble sampling: the generator and transforms are exact and portable, Latin hypercube
// strata hold one member each, the distributions have their moments, bad entries are refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <cstdio>
#include <random>

#include "sphflood/core/error.hpp"
#include "sphflood/ensemble/reduction.hpp"
#include "sphflood/ensemble/sampling.hpp"

namespace {

using namespace sphflood;
using namespace sphflood::ensemble;

EnsemblePlan plan_of(const std::string& vary, std::int64_t members, const std::string& sampling = "latin_hypercube") {
  scene::Scene sc;
  sc.set("ensemble.vary", vary, "test");
  sc.set("ensemble.members", std::to_string(members), "test");
  sc.set("ensemble.sampling", sampling, "test");
  return parse_plan(sc);
}

TEST(EnsembleSampling, GeneratorIsTheStandardOne) {
  // The C++ standard fixes mt19937_64's 10000th output from the default seed ([rand.predef]):
  // the draws depend on nothing but the seed, on any standard library.
  std::mt19937_64 rng;
  rng.discard(9999);
  EXPECT_EQ(rng(), 9981545732273789042ull);
}

TEST(EnsembleSampling, NormalQuantileToTheLastDigits) {
  // Reference values of Phi^-1 (Wichura 1988, AS 241, 16 digits).
  EXPECT_NEAR(normal_quantile(0.975), 1.959963984540054, 1e-14);
  EXPECT_NEAR(normal_quantile(0.5), 0.0, 1e-15);
  EXPECT_NEAR(normal_quantile(0.1), -1.281551565544601, 1e-14);
  EXPECT_NEAR(normal_quantile(1e-10), -6.361340902404056, 1e-12);
  // Symmetric to the bit where 1 - u is exact (dyadic u).
  for (double u : {0x1p-20, 0x1p-7, 0.25, 0.375}) EXPECT_EQ(normal_quantile(u), -normal_quantile(1.0 - u)) << u;
  EXPECT_NEAR(normal_quantile(1.0 - 1e-10), 6.361340902404056, 1e-5);  // 1 - 1e-10 itself is rounded
  EXPECT_THROW(normal_quantile(0.0), Error);
}

TEST(EnsembleSampling, LatinHypercubePutsOneMemberInEveryStratum) {
  const std::int64_t m = 50;
  const std::size_t dims = 3;
  const auto u = unit_samples(Sampling::kLatinHypercube, m, dims, 7);
  for (std::size_t d = 0; d < dims; ++d) {
    std::vector<int> strata;
    for (std::int64_t i = 0; i < m; ++i) {
      const double x = u[static_cast<std::size_t>(i) * dims + d];
      ASSERT_GT(x, 0.0);
      ASSERT_LT(x, 1.0);
      strata.push_back(static_cast<int>(x * m));
    }
    std::sort(strata.begin(), strata.end());
    for (int k = 0; k < m; ++k) EXPECT_EQ(strata[k], k) << "dimension " << d;
  }
}

TEST(EnsembleSampling, SameSeedSameMembersOtherSeedOthers) {
  const auto a = unit_samples(Sampling::kMonteCarlo, 20, 2, 42), b = unit_samples(Sampling::kMonteCarlo, 20, 2, 42);
  const auto c = unit_samples(Sampling::kMonteCarlo, 20, 2, 43);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  // The first Monte Carlo coordinate is the top 53 bits of mt19937_64(42)'s first output, plus
  // half a unit, over 2^53: the written-out transform, checked bit for bit.
  std::mt19937_64 rng(42);
  EXPECT_EQ(a[0], (static_cast<double>(rng() >> 11) + 0.5) * 0x1.0p-53);
}

TEST(EnsembleSampling, DistributionsHaveTheirMoments) {
  const std::int64_t m = 3000;
  const auto plan = plan_of("roughness=lognormal(0.035,0.3); transport.alpha_long=normal(6,1.5);"
                            "transport.alpha_trans=uniform(0.3,0.9); time.cfl=choice(0.1,0.2,0.3)", m);
  ASSERT_EQ(plan.varied.size(), 4u);
  const auto members = sample_members(plan);
  std::vector<double> col[4];
  for (const auto& mv : members)
    for (int k = 0; k < 4; ++k) col[k].push_back(mv.values[k]);
  const auto mean = [](const std::vector<double>& v) { return std::accumulate(v.begin(), v.end(), 0.0) / v.size(); };
  const auto sd = [&](const std::vector<double>& v) {
    const double mu = mean(v);
    double s = 0.0;
    for (double x : v) s += (x - mu) * (x - mu);
    return std::sqrt(s / (v.size() - 1));
  };
  // Latin hypercube strata make the sample moments far tighter than Monte Carlo's 1/sqrt(M)
  // (sd / sqrt(3000) = 0.027 for the normal mean). Measured at M = 3000: ln X mean off by 9e-6
  // and sd by 1.6e-5, the normal mean by 2.4e-4 and sd by 1.9e-3, the uniform mean by 1e-6; the
  // bounds leave a factor of about 10.
  std::vector<double> logs;
  for (double x : col[0]) logs.push_back(std::log(x));
  EXPECT_NEAR(mean(logs), std::log(0.035), 1e-4);
  EXPECT_NEAR(sd(logs), 0.3, 2e-4);
  EXPECT_NEAR(mean(col[1]), 6.0, 2.5e-3);
  EXPECT_NEAR(sd(col[1]), 1.5, 2e-2);
  EXPECT_NEAR(mean(col[2]), 0.6, 1e-5);
  for (double x : col[2]) ASSERT_TRUE(x > 0.3 && x < 0.9);
  // choice: every value exactly M/3 times (one stratum third each).
  for (double v : {0.1, 0.2, 0.3}) EXPECT_EQ(std::count(col[3].begin(), col[3].end(), v), m / 3) << v;
}

TEST(EnsembleSampling, SourceDiscIsUniformOverItsArea) {
  scene::Scene sc;
  sc.set("ensemble.source_disc", "1000,2000,50", "test");
  sc.set("ensemble.members", "400", "test");
  const auto plan = parse_plan(sc);
  ASSERT_EQ(plan.dimensions(), 2u);
  const auto members = sample_members(plan);
  int inner = 0;
  for (const auto& mv : members) {
    const double r = (mv.source - Vec2(1000.0, 2000.0)).norm();
    ASSERT_LE(r, 50.0);
    inner += r < 25.0;
  }
  // A quarter of the area lies within R/2; the radius stratum is exact under the hypercube.
  EXPECT_EQ(inner, 100);
}

TEST(EnsembleSampling, IntegerKeysAreRounded) {
  const auto plan = plan_of("swe.nr_every=uniform(1,4)", 100);
  for (const auto& mv : sample_members(plan)) {
    EXPECT_EQ(mv.values[0], std::round(mv.values[0]));
    EXPECT_EQ(value_text(plan.varied[0], mv.values[0]).find('.'), std::string::npos);
  }
}

TEST(EnsembleSampling, BadEntriesNameTheKeyAndTheFix) {
  const auto message = [](const std::string& vary) {
    try {
      plan_of(vary, 10);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("rougness=uniform(0.02,0.05)").find("did you mean 'roughness'"), std::string::npos);
  EXPECT_NE(message("swe.pressure=choice(1,2)").find("not a numeric key"), std::string::npos);
  EXPECT_NE(message("roughness=gamma(1,2)").find("unknown distribution 'gamma'"), std::string::npos);
  EXPECT_NE(message("roughness=normal(0.03,0)").find("sd > 0"), std::string::npos);
  EXPECT_NE(message("roughness=uniform(0.05,0.02)").find("lo < hi"), std::string::npos);
  EXPECT_NE(message("roughness=uniform(0.05)").find("takes (lo,hi)"), std::string::npos);
  EXPECT_NE(message("roughness 0.03").find("KEY=DIST"), std::string::npos);
  EXPECT_NE(message("roughness=uniform(0.02,0.05); roughness=uniform(0.02,0.04)").find("varied twice"),
            std::string::npos);
}

TEST(EnsembleQuantile, TypeSevenWithNeverAsInfinity) {
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(quantile_sorted({1, 2, 3, 4}, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(quantile_sorted({1, 2, 3, 4}, 0.1), 1.3);
  EXPECT_DOUBLE_EQ(quantile_sorted({1, 2, 3, 4}, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(quantile_sorted({5}, 0.9), 5.0);
  EXPECT_EQ(quantile_sorted({1, 2, inf, inf}, 0.5), inf);
  EXPECT_DOUBLE_EQ(quantile_sorted({1, 2, inf, inf}, 0.1), 1.3);
}

}  // namespace

namespace {

// Even-odd point in polygon.
bool in_polygon(const std::vector<sphflood::Vec2>& poly, const sphflood::Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
    if ((poly[i].y() > p.y()) != (poly[j].y() > p.y()) &&
        p.x() < (poly[j].x() - poly[i].x()) * (p.y() - poly[i].y()) / (poly[j].y() - poly[i].y()) + poly[i].x())
      in = !in;
  return in;
}

TEST(EnsembleSampling, SourcePolygonIsUniformOverItsArea) {
  // An L of three unit squares (clockwise, concave): each square holds a third of the members.
  sphflood::scene::Scene sc;
  sc.set("ensemble.source_polygon", "0,0; 0,2; 1,2; 1,1; 2,1; 2,0", "test");
  sc.set("ensemble.members", "3000", "test");
  const auto plan = sphflood::ensemble::parse_plan(sc);
  ASSERT_EQ(plan.dimensions(), 2u);
  const auto members = sphflood::ensemble::sample_members(plan);
  int upper = 0, right = 0;
  for (const auto& mv : members) {
    ASSERT_TRUE(in_polygon(plan.source_polygon, mv.source)) << mv.source.transpose();
    upper += mv.source.y() > 1.0;
    right += mv.source.x() > 1.0;
  }
  // The triangles straddle the squares' edges, so the squares are not strata: the bound is three
  // binomial standard errors, sqrt(3000 / 3 * 2 / 3) = 25.8 (measured 984 and 992; 600 000 Monte
  // Carlo points gave shares 0.3339 and 0.3332, standard error 0.0006).
  std::printf("source polygon: %d of 3000 in the upper square, %d in the right one (1000 each exact)\n", upper, right);
  EXPECT_NEAR(upper, 1000, 78);
  EXPECT_NEAR(right, 1000, 78);
}

TEST(EnsembleSampling, SelfCrossingPolygonIsRefused) {
  sphflood::scene::Scene sc;
  sc.set("ensemble.source_polygon", "0,0; 2,2; 2,0; 0,2", "test");
  try {
    sphflood::ensemble::parse_plan(sc);
    FAIL() << "a bowtie was accepted";
  } catch (const sphflood::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("crosses itself"), std::string::npos) << e.what();
  }
  sc.set("ensemble.source_polygon", "", "test");
  sc.set("ensemble.source_disc", "0,0,1", "test");
  sc.set("ensemble.source_polygon", "0,0; 1,0; 0,1", "test");
  EXPECT_THROW(sphflood::ensemble::parse_plan(sc), sphflood::InputError);  // both regions
}

}  // namespace
