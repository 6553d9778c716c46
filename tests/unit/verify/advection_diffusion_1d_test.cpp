// 1-D box source and Ogata-Banks inflow solutions against the reference CSVs, and their moments.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "sphflood/verify/advection_diffusion_1d.hpp"
#include "sphflood/verify/csv_table.hpp"

namespace {

using sphflood::verify::BoxSource1D;
using sphflood::verify::CsvTable;
using sphflood::verify::OgataBanks1D;

std::string reference(const std::string& name) {
  return std::string(SPHFLOOD_TEST_DATA) + "/reference/" + name;
}

std::string file_name(const char* kind, double d, double t) {
  char buffer[96];
  std::snprintf(buffer, sizeof buffer, "advdiff1d_%s_D%g_t%g.csv", kind, d, t);
  return buffer;
}

struct Difference {
  double absolute = 0.0;
  double relative = 0.0;  // where the reference exceeds 1e-100 (it writes |C| < 1e-200 as 0)
};

template <class Solution>
Difference compare(const Solution& solution, const std::string& file, double t) {
  const auto table = CsvTable::read(reference(file));
  const auto& x = table.column("x");
  const auto& c = table.column("C");
  EXPECT_EQ(table.rows(), 2001u) << file;
  Difference worst;
  for (std::size_t i = 0; i < table.rows(); ++i) {
    const double error = std::abs(solution.concentration(x[i], t) - c[i]);
    worst.absolute = std::max(worst.absolute, error);
    if (std::abs(c[i]) > 1e-100) worst.relative = std::max(worst.relative, error / std::abs(c[i]));
  }
  return worst;
}

TEST(BoxSource1D, MatchesReferenceFiles) {
  for (double d : {0.0, 5.0, 50.0}) {
    for (double t : {1300.0, 2600.0}) {
      BoxSource1D box;
      box.diffusivity = d;
      const auto worst = compare(box, file_name("box", d, t), t);
      // Measured: 0 for D = 0 (both write 0, 0.5 and 1 exactly); for D = 5 and 50 at most
      // 5.0e-14 absolute and 4.9e-13 relative, the rounding of the file's 13 digits, down to
      // C ~ 1e-200 in the tails (erf differences evaluated as erfc differences there).
      EXPECT_LT(worst.absolute, 1e-13) << "D = " << d << ", t = " << t;
      EXPECT_LT(worst.relative, 1e-12) << "D = " << d << ", t = " << t;
      if (d == 0.0) {
        EXPECT_EQ(worst.absolute, 0.0);
      }
    }
  }
  BoxSource1D box;
  const auto initial = compare(box, "advdiff1d_box_t0.csv", 0.0);
  EXPECT_EQ(initial.absolute, 0.0);
}

TEST(BoxSource1D, MassCentroidAndVariance) {
  // Trapezoid rule on the reference grid x = 0..10000, dx = 5. It is exact for the D = 0 box,
  // whose edges fall on nodes with C = 1/2, and spectrally accurate for the smooth D > 0
  // profiles. Measured: mass 500 to <= 7e-16 relative, centroid 1250 + u t to 4e-12 m and
  // variance 500^2/12 + 2 D t to 1.1e-15 relative, except D = 50 at t = 2600, whose tail
  // reaches the window's end x = 10000 (4.6 sqrt(4 D t) from the centroid): 7.3e-12, 2.6e-8 m
  // and 3.3e-10 (the reference README reports the same: < 1e-11, 3e-8 m, 3e-10).
  for (double d : {0.0, 5.0, 50.0}) {
    for (double t : {0.0, 1300.0, 2600.0}) {
      BoxSource1D box;
      box.diffusivity = d;
      const auto weight = [](int i) { return (i == 0 || i == 2000) ? 2.5 : 5.0; };
      double mass = 0.0, first = 0.0;
      for (int i = 0; i <= 2000; ++i) {
        const double x = 5.0 * i;
        mass += weight(i) * box.concentration(x, t);
        first += weight(i) * box.concentration(x, t) * x;
      }
      const double centroid = first / mass;
      double second = 0.0;
      for (int i = 0; i <= 2000; ++i) {
        const double x = 5.0 * i;
        second += weight(i) * box.concentration(x, t) * (x - centroid) * (x - centroid);
      }
      EXPECT_DOUBLE_EQ(box.mass(), 500.0);
      EXPECT_NEAR(mass, 500.0, 2e-11 * 500.0) << d << " " << t;
      EXPECT_NEAR(centroid, box.centroid(t), 1e-7) << d << " " << t;
      if (d == 0.0) {
        EXPECT_EQ(mass, 500.0);
        EXPECT_EQ(centroid, box.centroid(t));
      }
      // The sampled box has no variance 500^2/12 (the 5 m grid adds dx^2/6), so only D t > 0.
      if (d > 0.0 && t > 0.0) {
        EXPECT_NEAR(second / mass, box.variance(t), 1e-9 * box.variance(t)) << d << " " << t;
      }
    }
  }
}

TEST(OgataBanks1D, MatchesReferenceFiles) {
  for (double d : {0.0, 5.0, 50.0}) {
    for (double t : {1300.0, 2600.0}) {
      OgataBanks1D inflow;
      inflow.diffusivity = d;
      const auto worst = compare(inflow, file_name("inflow", d, t), t);
      // Measured: 0 for D = 0; otherwise <= 5.0e-14 absolute, 4.7e-13 relative (13 digits).
      EXPECT_LT(worst.absolute, 1e-13) << "D = " << d << ", t = " << t;
      EXPECT_LT(worst.relative, 1e-12) << "D = " << d << ", t = " << t;
      if (d == 0.0) {
        EXPECT_EQ(worst.absolute, 0.0);
      }
    }
  }
}

TEST(OgataBanks1D, InletValueFrontAndLimits) {
  OgataBanks1D inflow;
  inflow.diffusivity = 50.0;
  for (double t : {1.0, 100.0, 1300.0, 2600.0}) {
    // C(0+, t) = (erfc(-z) + erfc(z)) / 2 = 1: the Dirichlet inlet (|dC/dx| < 0.1 m^-1 here).
    EXPECT_NEAR(inflow.concentration(1e-12, t), 1.0, 1e-12) << t;
    // At x = u t the first term is 1/2 and the second (1/2) erfcx(u sqrt(t / D)): 0.37 at
    // t = 1 s, 0.03 at t = 1300 s. Checks the erfcx form against the plain product.
    const double z = 2.0 * std::sqrt(t / 50.0);
    EXPECT_NEAR(inflow.concentration(inflow.front_position(t), t),
                0.5 + 0.5 * std::exp(z * z) * std::erfc(z), 1e-14) << t;
  }
  // At x = 1e5 m, u x / D = 4000: exp(u x / D) alone would overflow, the erfcx form gives 0.
  EXPECT_EQ(inflow.concentration(1e5, 2600.0), 0.0);
  EXPECT_TRUE(std::isfinite(inflow.concentration(5300.0, 2600.0)));
  EXPECT_EQ(inflow.concentration(-1.0, 10.0), 1.0);
  EXPECT_EQ(inflow.concentration(10.0, 0.0), 0.0);

  // Small D tends to the step c0 H(u t - x).
  OgataBanks1D sharp;
  sharp.diffusivity = 1e-6;
  EXPECT_NEAR(sharp.concentration(2590.0, 1300.0), 1.0, 1e-15);
  EXPECT_NEAR(sharp.concentration(2610.0, 1300.0), 0.0, 1e-15);
}

}  // namespace
