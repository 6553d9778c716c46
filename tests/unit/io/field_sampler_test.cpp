// Field sampling: the strip scatter on the output grid and the binned gauge lookup give the bits
// of the plain sweeps over every cell and every particle, for 1 and 2 threads.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <utility>
#include <vector>

#include "sphflood/io/envelopes.hpp"
#include "sphflood/io/field_sampler.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace {

using namespace sphflood;
using Kernel = kernels::CubicSpline2D;

// Random particles (SoA, so that ParticleFields can point at them) over part of a grid, with
// smoothing lengths from a third to three cells and some h above 2 h0 (the capped support).
struct Particles {
  std::vector<double> x, y, mass, rho, h, h0, u, v, conc, bed;
  io::ParticleFields fields() const { return {x, y, mass, rho, h, h0, u, v, conc, bed}; }
};

Particles random_particles(std::size_t n, unsigned seed, double x0, double x1, double y0, double y1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1), unit(0.0, 1.0);
  Particles p;
  for (std::size_t j = 0; j < n; ++j) {
    const double d = 0.01 + 2.0 * unit(rng);  // depth, m
    p.x.push_back(ux(rng));
    p.y.push_back(uy(rng));
    p.h0.push_back(0.7 + 4.0 * unit(rng));
    p.h.push_back(p.h0.back() * (0.8 + 2.0 * unit(rng)));
    p.rho.push_back(kWaterDensity * d);
    p.mass.push_back(p.rho.back() * (1.0 + unit(rng)));
    p.u.push_back(2.0 * unit(rng) - 1.0);
    p.v.push_back(2.0 * unit(rng) - 1.0);
    p.conc.push_back(unit(rng) < 0.3 ? 0.0 : unit(rng));
    p.bed.push_back(100.0 + 0.05 * p.x.back() + 0.3 * unit(rng));
  }
  return p;
}

// A 2 m grid of 90 x 70 cells, north up, local origin at its lower-left corner.
terrain::GeoReference test_grid() {
  terrain::GeoReference g;
  g.width = 90;
  g.height = 70;
  g.geotransform = {500000.0, 2.0, 0.0, 4400140.0, 0.0, -2.0};
  g.set_origin_lower_left();
  return g;
}

// The bed at pixel centres: a plane, NaN on a block (never wet).
std::vector<double> test_bed(const terrain::GeoReference& g) {
  std::vector<double> bed(static_cast<std::size_t>(g.width) * g.height);
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      const Vec2 p = g.cell_centre_local(c, r);
      bed[static_cast<std::size_t>(r) * g.width + c] =
          c > 60 && c < 70 && r > 10 && r < 20 ? std::numeric_limits<double>::quiet_NaN() : 100.0 + 0.05 * p.x();
    }
  return bed;
}

struct Sample {
  std::vector<std::uint8_t> wet;
  std::vector<double> depth, speed, conc;
};

Sample copy_of(const io::GridSampler& s) {
  Sample out;
  for (std::size_t k = 0; k < s.size(); ++k) {
    out.wet.push_back(s.wet(k) ? 1 : 0);
    out.depth.push_back(s.depth(k));
    out.speed.push_back(s.speed(k));
    out.conc.push_back(s.conc(k));
  }
  return out;
}

// The output grid's kernel weight: W = w_scale f(r / h) with r = sqrt(dx^2 + dy^2).
double grid_weight(double dx, double dy, double h) {
  const Kernel::AtH k(h);
  return k.w_scale * Kernel::shape(std::sqrt(dx * dx + dy * dy) * k.inv_h);
}
// The textbook form, W(hypot(dx, dy), h) (the gauges' and the sampler's before).
double textbook_weight(double dx, double dy, double h) { return Kernel::value(std::hypot(dx, dy), h); }

// The estimates' supports H_j, written out (field_sampler.hpp).
double support(const Particles& p, std::size_t j, io::SurfaceEstimate e = io::kDefaultSurfaceEstimate) {
  switch (e) {
    case io::SurfaceEstimate::kShepardFullH: return p.h[j];
    case io::SurfaceEstimate::kShepardReferenceH: return p.h0[j];
    case io::SurfaceEstimate::kShepardClampedH: return std::clamp(p.h[j], p.h0[j], 2.0 * p.h0[j]);
    default: return std::min(p.h[j], 2.0 * p.h0[j]);
  }
}

constexpr io::SurfaceEstimate kEveryEstimate[] = {
    io::SurfaceEstimate::kShepard, io::SurfaceEstimate::kShepardFullH, io::SurfaceEstimate::kShepardReferenceH,
    io::SurfaceEstimate::kShepardClampedH, io::SurfaceEstimate::kDepthSum};

// The reference: every cell, every particle in ascending index, the sampler's formulas.
template <class Weight = double (*)(double, double, double)>
Sample brute_force(const terrain::GeoReference& g, const std::vector<double>& bed, const Particles& p,
                   double dry_depth, Weight weight_of = grid_weight,
                   io::SurfaceEstimate estimate = io::kDefaultSurfaceEstimate) {
  Sample out;
  for (int r = 0; r < g.height; ++r)
    for (int c = 0; c < g.width; ++c) {
      const double cx = g.geotransform[0] + (c + 0.5) * g.geotransform[1] - g.origin.x();
      const double cy = g.geotransform[3] + (r + 0.5) * g.geotransform[5] - g.origin.y();
      double sum = 0.0, weight = 0.0, surface = 0.0, speed = 0.0, conc = 0.0;
      for (std::size_t j = 0; j < p.x.size(); ++j) {
        const double kw = weight_of(cx - p.x[j], cy - p.y[j], support(p, j, estimate));
        if (kw <= 0.0) continue;
        const double volume = p.mass[j] / p.rho[j];
        sum += p.mass[j] / kWaterDensity * kw;
        weight += volume * kw;
        surface += volume * kw * (p.bed[j] + p.rho[j] / kWaterDensity);
        speed += volume * kw * std::sqrt(p.u[j] * p.u[j] + p.v[j] * p.v[j]);  // the sampler's |v|
        conc += volume * kw * p.conc[j];
      }
      const double b = bed[static_cast<std::size_t>(r) * g.width + c];
      // The depth sum itself, or the Shepard surface above the bed (NaN bed: never wet).
      const bool shepard = estimate != io::SurfaceEstimate::kDepthSum;
      const bool near = sum >= (shepard ? 0.1 : 1.0) * dry_depth && weight > 0.0;
      const double d = !near ? 0.0 : shepard ? surface / weight - b : sum;
      const bool wet = near && d >= dry_depth && !std::isnan(b);
      out.wet.push_back(wet ? 1 : 0);
      out.depth.push_back(wet ? d : 0.0);
      out.speed.push_back(wet ? speed / weight : 0.0);
      out.conc.push_back(wet ? conc / weight : 0.0);
    }
  return out;
}

// Bit-for-bit equality, with the number of wet cells so that an all-dry grid cannot pass.
std::size_t expect_same(const Sample& a, const Sample& b) {
  EXPECT_EQ(a.wet, b.wet);
  std::size_t mismatches = 0;
  for (std::size_t k = 0; k < a.depth.size(); ++k)
    if (a.depth[k] != b.depth[k] || a.speed[k] != b.speed[k] || a.conc[k] != b.conc[k]) ++mismatches;
  EXPECT_EQ(mismatches, 0u);
  return static_cast<std::size_t>(std::accumulate(a.wet.begin(), a.wet.end(), 0));
}

class ThreadCount : public ::testing::Test {
 protected:
  void TearDown() override { omp_set_num_threads(threads_); }
  int threads_ = omp_get_max_threads();
};

using GridSamplerTest = ThreadCount;

TEST_F(GridSamplerTest, EqualsTheSweepOverEveryCellAndClearsWhatTheLastSampleReached) {
  const auto g = test_grid();
  const auto bed = test_bed(g);
  const double dry = 0.01;
  // Two steps with the water in different places: the second must leave no trace of the first.
  const Particles first = random_particles(600, 1, 10.0, 120.0, 20.0, 120.0);
  const Particles second = random_particles(500, 2, 60.0, 170.0, 0.0, 60.0);
  for (const auto e : kEveryEstimate) {
    io::GridSampler sampler(g, bed, dry, e);
    for (const int threads : {1, 2}) {
      omp_set_num_threads(threads);
      sampler.sample(first.fields());
      const std::size_t wet_first = expect_same(copy_of(sampler), brute_force(g, bed, first, dry, grid_weight, e));
      sampler.sample(second.fields());
      const std::size_t wet_second = expect_same(copy_of(sampler), brute_force(g, bed, second, dry, grid_weight, e));
      EXPECT_GT(wet_first, 1000u) << static_cast<int>(e);
      EXPECT_GT(wet_second, 1000u) << static_cast<int>(e);
    }
  }
}

// The sqrt form differs from the textbook kernel only by round-off.
TEST(GridSampler, WeightsAreTheKernelsUpToRoundOff) {
  const auto g = test_grid();
  const auto bed = test_bed(g);
  const Particles p = random_particles(600, 8, 10.0, 170.0, 10.0, 130.0);
  const Sample fast = brute_force(g, bed, p, 0.01), textbook = brute_force(g, bed, p, 0.01, textbook_weight);
  EXPECT_EQ(fast.wet, textbook.wet);
  double worst = 0.0;
  for (std::size_t k = 0; k < fast.depth.size(); ++k)
    for (const auto& [a, b] : {std::pair{fast.depth[k], textbook.depth[k]}, std::pair{fast.conc[k], textbook.conc[k]},
                               std::pair{fast.speed[k], textbook.speed[k]}})
      worst = std::max(worst, std::abs(a - b) / std::max(std::abs(b), 1e-300));
  EXPECT_LT(worst, 1e-12);
  EXPECT_GT(std::accumulate(fast.wet.begin(), fast.wet.end(), 0), 1000);
}

TEST_F(GridSamplerTest, SameBitsOnOneAndTwoThreads) {
  const auto g = test_grid();
  const auto bed = test_bed(g);
  const Particles p = random_particles(3000, 3, -5.0, 185.0, -5.0, 145.0);  // some beyond the edges
  io::GridSampler sampler(g, bed, 0.01);
  omp_set_num_threads(1);
  sampler.sample(p.fields());
  const Sample one = copy_of(sampler);
  const std::size_t strips_one = sampler.strip_count();
  omp_set_num_threads(2);
  sampler.sample(p.fields());
  EXPECT_GT(sampler.strip_count(), strips_one);  // other strips, split between two threads
  EXPECT_GT(expect_same(copy_of(sampler), one), 4000u);
  // Every wet cell is among the reached ones.
  std::vector<std::uint8_t> reached(sampler.size(), 0);
  for (std::size_t s = 0; s < sampler.strip_count(); ++s)
    for (const std::size_t k : sampler.reached(s)) reached[k] = 1;
  for (std::size_t k = 0; k < sampler.size(); ++k)
    if (sampler.wet(k)) {
      EXPECT_TRUE(reached[k]) << "cell " << k;
    }
}

// The per-step sample leaves out the velocity components; its depth, speed and C are the
// bits of the full sample, and the velocity of the full one is the Shepard average of u and v.
TEST(GridSampler, EnvelopeSampleSkipsOnlyTheVelocity) {
  const auto g = test_grid();
  const auto bed = test_bed(g);
  const Particles p = random_particles(800, 5, 10.0, 170.0, 10.0, 130.0);
  io::GridSampler sampler(g, bed, 0.01);
  sampler.sample(p.fields(), {}, io::GridSampler::Fields::kEnvelopes);
  EXPECT_FALSE(sampler.has_velocity());
  const Sample lean = copy_of(sampler);
  std::size_t nonzero_velocity = 0;
  for (std::size_t k = 0; k < sampler.size(); ++k) nonzero_velocity += sampler.u(k) != 0.0 || sampler.v(k) != 0.0;
  EXPECT_EQ(nonzero_velocity, 0u);
  sampler.sample(p.fields(), {}, io::GridSampler::Fields::kWithVelocity);
  EXPECT_TRUE(sampler.has_velocity());
  EXPECT_GT(expect_same(copy_of(sampler), lean), 1000u);
  // |average of v| <= average of |v| cell by cell, with the velocity present where it is wet.
  std::size_t moving = 0;
  for (std::size_t k = 0; k < sampler.size(); ++k)
    if (sampler.wet(k)) {
      EXPECT_LE(std::hypot(sampler.u(k), sampler.v(k)), sampler.speed(k) * (1.0 + 1e-12)) << "cell " << k;
      moving += std::hypot(sampler.u(k), sampler.v(k)) > 0.0;
    }
  EXPECT_GT(moving, 1000u);
}

TEST_F(GridSamplerTest, EnvelopesFoldTheReachedCellsLikeEveryCell) {
  const auto g = test_grid();
  const auto bed = test_bed(g);
  const double dry = 0.01;
  io::GridSampler sampler(g, bed, dry);
  io::Envelopes envelopes(sampler.size(), bed, {0.2, 0.05});
  const Particles a = random_particles(800, 4, 10.0, 120.0, 20.0, 120.0);
  const Particles b = random_particles(800, 5, 40.0, 150.0, 0.0, 100.0);
  omp_set_num_threads(2);
  sampler.sample(a.fields());
  envelopes.update(sampler, 1.0);
  sampler.sample(b.fields());
  envelopes.update(sampler, 2.0);
  const Sample ra = brute_force(g, bed, a, dry), rb = brute_force(g, bed, b, dry);
  std::size_t both = 0, interpolated = 0;
  for (std::size_t k = 0; k < sampler.size(); ++k) {
    const double expected = ra.wet[k] && rb.wet[k] ? std::max(ra.depth[k], rb.depth[k])
                            : ra.wet[k]            ? ra.depth[k]
                            : rb.wet[k]            ? rb.depth[k]
                                                   : std::numeric_limits<double>::quiet_NaN();
    if (std::isnan(expected)) {
      EXPECT_TRUE(std::isnan(envelopes.max_depth()[k])) << "cell " << k;
    } else {
      EXPECT_EQ(envelopes.max_depth()[k], expected) << "cell " << k;
    }
    // An arrival at the second sample lies where the line from the first sample's C (0 where
    // it was dry) to the second's crosses the threshold.
    const double c_before = ra.wet[k] ? ra.conc[k] : 0.0;
    const double arrival = ra.wet[k] && ra.conc[k] >= 0.2   ? 1.0
                           : rb.wet[k] && rb.conc[k] >= 0.2 ? io::crossing_time(1.0, c_before, 2.0, rb.conc[k], 0.2)
                                                            : std::numeric_limits<double>::quiet_NaN();
    if (!std::isnan(arrival) && arrival > 1.0) {
      EXPECT_GT(arrival, 1.0);
      EXPECT_LE(arrival, 2.0);
      interpolated += arrival < 2.0;
    }
    if (std::isnan(arrival)) {
      EXPECT_TRUE(std::isnan(envelopes.arrival()[k])) << "cell " << k;
    } else {
      EXPECT_EQ(envelopes.arrival()[k], arrival) << "cell " << k;
    }
    both += ra.wet[k] && rb.wet[k];
  }
  EXPECT_GT(both, 500u);
  EXPECT_GT(interpolated, 100u);
}

TEST(Envelopes, ArrivalLiesWhereTheLineBetweenTwoSamplesCrossesTheThreshold) {
  // From 0.1 m at t = 10 s to 0.5 m at t = 12 s, 0.2 m is reached a quarter of the way.
  EXPECT_DOUBLE_EQ(io::crossing_time(10.0, 0.1, 12.0, 0.5, 0.2), 10.5);
  // Reached exactly at the later sample: its time.
  EXPECT_DOUBLE_EQ(io::crossing_time(10.0, 0.0, 12.0, 0.2, 0.2), 12.0);
}

// The gauges' lookup: the particles in the bins around a point, in ascending order, give the
// sample of the sweep over every particle (gauges keep the textbook kernel).
io::PointSample point_brute_force(const Particles& p, Vec2 q, double bed, double dry_depth) {
  double sum = 0.0, weight = 0.0, surface = 0.0, speed = 0.0, conc = 0.0;
  for (std::size_t j = 0; j < p.x.size(); ++j) {
    const double kw = Kernel::value(std::hypot(q.x() - p.x[j], q.y() - p.y[j]), support(p, j));
    if (kw <= 0.0) continue;
    const double vw = p.mass[j] / p.rho[j] * kw;
    sum += p.mass[j] / kWaterDensity * kw;
    weight += vw;
    surface += vw * (p.bed[j] + p.rho[j] / kWaterDensity);
    speed += vw * std::sqrt(p.u[j] * p.u[j] + p.v[j] * p.v[j]);  // the sampler's |v|
    conc += vw * p.conc[j];
  }
  io::PointSample s;
  const bool near = sum >= 0.1 * dry_depth && weight > 0.0;
  const double d = near ? surface / weight - bed : 0.0;
  s.wet = near && d >= dry_depth;
  if (s.wet) {
    s.depth = d;
    s.speed = speed / weight;
    s.conc = conc / weight;
  }
  return s;
}

TEST(ParticleBins, GaugeSamplesEqualTheSweepOverEveryParticle) {
  const Particles p = random_particles(4000, 6, 0.0, 400.0, 0.0, 250.0);
  io::ParticleBins bins;
  bins.build(p.fields());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-30.0, 430.0), uy(-30.0, 280.0);
  std::vector<std::uint32_t> near;
  int wet = 0;
  for (int g = 0; g < 500; ++g) {
    const Vec2 q(ux(rng), uy(rng));
    const double bed = 100.0 + 0.05 * q.x();
    bins.candidates(q, near);
    ASSERT_TRUE(std::is_sorted(near.begin(), near.end()));
    EXPECT_LT(near.size(), p.x.size() / 4) << "the lookup visits only nearby particles";
    const io::PointSample a = io::sample_point(p.fields(), near, q, bed, 0.01);
    const io::PointSample b = point_brute_force(p, q, bed, 0.01);
    EXPECT_EQ(a.wet, b.wet) << "point " << g;
    EXPECT_EQ(a.depth, b.depth) << "point " << g;
    EXPECT_EQ(a.speed, b.speed) << "point " << g;
    EXPECT_EQ(a.conc, b.conc) << "point " << g;
    wet += a.wet;
  }
  EXPECT_GT(wet, 300);
}

TEST(ParticleBins, NoParticlesMeansNoCandidates) {
  const Particles none;
  io::ParticleBins bins;
  bins.build(none.fields());
  std::vector<std::uint32_t> near{1, 2, 3};
  bins.candidates(Vec2(0.0, 0.0), near);
  EXPECT_TRUE(near.empty());
}

}  // namespace
