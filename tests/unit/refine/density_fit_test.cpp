// The density fit after a split: it restores the scatter density at every particle within
// reach and touches nothing but the smoothing lengths.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "sphflood/kernels/cubic_spline.hpp"
#include "sphflood/refine/density_fit.hpp"
#include "sphflood/refine/refinement.hpp"

namespace {

using namespace sphflood;
using K = kernels::CubicSpline<2>;

// Every pair of a small set as candidates (no ghosts).
struct AllPairs {
  std::vector<std::size_t> offsets;
  std::vector<neighbors::Index> pairs;
  explicit AllPairs(std::size_t n) {
    offsets.push_back(0);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j = 0; j < n; ++j)
        if (j != i) pairs.push_back(static_cast<neighbors::Index>(j));
      offsets.push_back(pairs.size());
    }
  }
  refine::PairView view(std::size_t n) const { return {n, offsets, pairs, {}}; }
};

// rho_i = sum_j m_j W(r_ij, h_j) at the current h (held fixed: the test isolates the fit).
void scatter_density(particles::FluidParticles& f) {
  for (std::size_t i = 0; i < f.size(); ++i) {
    double s = 0.0;
    for (std::size_t j = 0; j < f.size(); ++j) s += f.mass[j] * K::value(std::hypot(f.x[i] - f.x[j], f.y[i] - f.y[j]), f.h[j]);
    f.rho[i] = s;
  }
}

double worst_error(const particles::FluidParticles& f, const std::vector<double>& target) {
  double worst = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i) worst = std::max(worst, std::abs(f.rho[i] / target[i] - 1.0));
  return worst;
}

// A 12 x 8 lattice (spacing 1 m, h 1.2 m) whose left half is split into squares: along the
// edge the daughters' h / 2 changes the densities by percents; the fit brings every density
// back to the lattice's own.
struct HalfSplitLattice {
  particles::FluidParticles f;
  std::vector<double> target;
  std::vector<std::uint8_t> changed;
  HalfSplitLattice() {
    for (int a = 0; a < 12; ++a)
      for (int b = 0; b < 8; ++b) f.add(a + 0.5, b + 0.5, 1000.0, 1000.0, 1.2, 0.1 * a);
    scatter_density(f);
    const particles::FluidParticles lattice = f;
    const std::size_t n = f.size();
    for (std::size_t i = 0; i < n; ++i) f.u[i] = f.u_full[i] = 0.0;
    changed.assign(n, 0);
    for (std::size_t i = 0; i < n; ++i)
      if (f.x[i] < 6.0) {
        refine::split_square(f, i);
        changed[i] = 1;
      }
    changed.resize(f.size(), 1);
    // Every target is the lattice's density field before the split, at the particle.
    for (std::size_t i = 0; i < f.size(); ++i) {
      double s = 0.0;
      for (std::size_t j = 0; j < n; ++j)
        s += lattice.mass[j] * K::value(std::hypot(f.x[i] - lattice.x[j], f.y[i] - lattice.y[j]), lattice.h[j]);
      target.push_back(s);
    }
    scatter_density(f);
  }
};

TEST(DensityFit, RestoresTheDensityAlongTheEdgeOfASplitZone) {
  HalfSplitLattice s;
  auto& f = s.f;
  const AllPairs all(f.size());
  std::vector<std::uint8_t> free;
  refine::mark_free_rows(f, all.view(f.size()), s.changed, 2, free);
  const double before = worst_error(f, s.target);
  EXPECT_GT(before, 1e-2);  // the square daughters' h / 2 at the edge: measured 0.45
  refine::DensityFitSettings settings;
  settings.passes = 30;
  settings.tolerance = 0.0;
  settings.max_growth = 4.0;  // every pair is a candidate here: no reach to respect
  const refine::DensityFitResult fit = refine::fit_density(f, all.view(f.size()), s.target, free, settings);
  EXPECT_DOUBLE_EQ(fit.before, before);
  scatter_density(f);
  const double worst = worst_error(f, s.target);
  // Measured 2.6e-4 after 30 steps, left at the lattice's outer rows (no wall ghosts cover them,
  // so their density falls off and no h restores it); 0.45 before the fit.
  EXPECT_LT(worst, 5e-4);
  std::printf("density fit: worst relative density change %.3g before, %.3g after\n", before, worst);
}

TEST(DensityFit, ChangesOnlySmoothingLengths) {
  HalfSplitLattice s;
  const particles::FluidParticles before = s.f;
  const AllPairs all(s.f.size());
  std::vector<std::uint8_t> free;
  refine::mark_free_rows(s.f, all.view(s.f.size()), s.changed, 2, free);
  scatter_density(s.f);
  refine::fit_smoothing_lengths(s.f, all.view(s.f.size()), s.f.rho, s.target, free, 0.03, 0.25);
  bool some_h_changed = false;
  for (std::size_t i = 0; i < s.f.size(); ++i) {
    // Water mass, momentum and pollutant stay exactly as the split left them.
    EXPECT_EQ(s.f.mass[i], before.mass[i]);
    EXPECT_EQ(s.f.x[i], before.x[i]);
    EXPECT_EQ(s.f.y[i], before.y[i]);
    EXPECT_EQ(s.f.u[i], before.u[i]);
    EXPECT_EQ(s.f.u_full[i], before.u_full[i]);
    EXPECT_EQ(s.f.conc[i], before.conc[i]);
    if (free[i] != refine::kFree) {
      EXPECT_EQ(s.f.h[i], before.h[i]);
    }
    some_h_changed |= s.f.h[i] != before.h[i];
  }
  EXPECT_TRUE(some_h_changed);
}

TEST(DensityFit, FreeRowsReachTwoRingsBeyondTheChangedOnes) {
  HalfSplitLattice s;
  const AllPairs all(s.f.size());
  std::vector<std::uint8_t> one, two;
  refine::mark_free_rows(s.f, all.view(s.f.size()), s.changed, 1, one);
  refine::mark_free_rows(s.f, all.view(s.f.size()), s.changed, 2, two);
  double reach_one = 0.0, reach_two = 0.0;
  for (std::size_t i = 0; i < s.f.size(); ++i) {
    if (one[i]) reach_one = std::max(reach_one, s.f.x[i]);
    if (two[i]) reach_two = std::max(reach_two, s.f.x[i]);
  }
  // Changed rows end at the daughters x = 5.75 m; the supports 2 h = 2.4 m of the unsplit
  // columns at 6.5, 7.5 m reach them, so one ring ends at 7.5 m and two at 9.5 m.
  EXPECT_DOUBLE_EQ(reach_one, 7.5);
  EXPECT_DOUBLE_EQ(reach_two, 9.5);
}

}  // namespace
