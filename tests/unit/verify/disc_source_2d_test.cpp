// The 2-D disc in uniform flow against the reference CSVs and against an independent polar-coordinate integral.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/verify/csv_table.hpp"
#include "sphflood/verify/disc_source_2d.hpp"
#include "sphflood/verify/special_functions.hpp"

namespace {

using sphflood::kPi;
using sphflood::Vec2;
using sphflood::verify::channel_kernel;
using sphflood::verify::ChannelSeries;
using sphflood::verify::CsvTable;
using sphflood::verify::DiscDomain;
using sphflood::verify::DiscSource2D;
using sphflood::verify::gauss_legendre;

std::string reference(const std::string& name) {
  return std::string(SPHFLOOD_TEST_DATA) + "/reference/" + name;
}

// The reference cases: R = 50 at (200, 200), U = 2.9 along x, D_L = 1e4, D_T = 1e4 or 1e3.
DiscSource2D reference_case(bool anisotropic, bool channel) {
  DiscSource2D disc;
  if (anisotropic) disc.d_trans = 1.0e3;
  if (channel) disc.domain = DiscDomain::kChannel;
  return disc;
}

struct Difference {
  double absolute = 0.0;
  double relative = 0.0;  // where the reference exceeds 1e-100
};

// Compares every `stride`-th node of a reference file.
Difference compare(const DiscSource2D& disc, const std::string& file, double t, std::size_t stride) {
  const auto table = CsvTable::read(reference(file));
  const auto& x = table.column("x");
  const auto& y = table.column("y");
  const auto& c = table.column("C");
  Difference worst;
  for (std::size_t i = 0; i < table.rows(); i += stride) {
    const double error = std::abs(disc.concentration(x[i], y[i], t) - c[i]);
    worst.absolute = std::max(worst.absolute, error);
    if (c[i] > 1e-100) worst.relative = std::max(worst.relative, error / c[i]);
  }
  return worst;
}

// Measured at every node, t = 50 and 300 (also at 120 and 200 when tried): at most 5.0e-14
// absolute and 4.9e-11 relative, which is the rounding of the files' 11 significant digits
// (C <= 7.8e-3 here). The same for the images and the cosine forms of the channel.
constexpr double kAbsoluteTolerance = 1e-13;
constexpr double kRelativeTolerance = 1e-10;

TEST(DiscSource2D, FreePlaneMatchesReferenceFiles) {
  for (const bool anisotropic : {false, true}) {
    for (const int t : {50, 300}) {
      const std::string file = std::string("advdiff2d_disc_") + (anisotropic ? "aniso" : "iso") +
                               "_t" + std::to_string(t) + ".csv";
      const auto worst = compare(reference_case(anisotropic, false), file, t, 1);
      EXPECT_LT(worst.absolute, kAbsoluteTolerance) << file;
      EXPECT_LT(worst.relative, kRelativeTolerance) << file;
    }
  }
}

TEST(DiscSource2D, ChannelMatchesReferenceFiles) {
  for (const bool anisotropic : {false, true}) {
    for (const int t : {50, 300}) {
      const std::string file = std::string("advdiff2d_disc_") + (anisotropic ? "aniso" : "iso") +
                               "_channel_t" + std::to_string(t) + ".csv";
      // kAuto picks the cosine series for these D t / W^2 >= 0.3; every node.
      auto disc = reference_case(anisotropic, true);
      auto worst = compare(disc, file, t, 1);
      EXPECT_LT(worst.absolute, kAbsoluteTolerance) << file;
      EXPECT_LT(worst.relative, kRelativeTolerance) << file;
      // The method of images, as the reference was made, needs ~60 terms here: every 9th node.
      disc.series = ChannelSeries::kImages;
      worst = compare(disc, file, t, 9);
      EXPECT_LT(worst.absolute, kAbsoluteTolerance) << file << " (images)";
      EXPECT_LT(worst.relative, kRelativeTolerance) << file << " (images)";
    }
  }
}

// Independent reference: the free-plane convolution in polar coordinates (rho, theta) around
// the evaluation point p, whose radial integral is elementary:
//   C(p) = c0 / (pi sqrt(a b)) int dtheta [exp(-rho_in^2 q) - exp(-rho_out^2 q)] / (2 q),
//   q(theta) = cos^2(theta)/a + sin^2(theta)/b,  a = 4 D_L t,  b = 4 D_T t,
// rho_in/out the distances along the ray to the disc's rim. Inside the disc rho_in = 0 and the
// integrand is smooth and periodic (trapezoid rule); outside, the rays within alpha = asin(R/d)
// of the centre hit the disc, and sin(beta) = sin(alpha) sin(psi) removes the square-root ends.
// Coordinates: (xi, eta) of p relative to the advected centre, xi along the flow.
double polar_reference(const DiscSource2D& disc, double xi, double eta, double t) {
  const double a = 4.0 * disc.d_long * t, b = 4.0 * disc.d_trans * t;
  const double radius = disc.radius;
  const auto radial = [&](double theta, double rho_in, double rho_out) {
    const double c = std::cos(theta), s = std::sin(theta);
    const double q = c * c / a + s * s / b;
    return (std::exp(-rho_in * rho_in * q) - std::exp(-rho_out * rho_out * q)) / (2.0 * q);
  };
  const double d = std::hypot(xi, eta);
  // Thousands of nearly equal terms: compensated (Neumaier) summation, or the reference's own
  // round-off (5e-14 measured) would exceed the difference being tested.
  double sum = 0.0, compensation = 0.0;
  const auto add = [&](double term) {
    const double next = sum + term;
    compensation += std::abs(sum) >= std::abs(term) ? (sum - next) + term : (term - next) + sum;
    sum = next;
  };
  if (d < radius) {
    const int n = 4000;
    for (int k = 0; k < n; ++k) {
      const double theta = 2.0 * kPi * k / n;
      const double along = -(xi * std::cos(theta) + eta * std::sin(theta));  // centre . e_theta
      const double rho_out = along + std::sqrt(along * along - d * d + radius * radius);
      add(radial(theta, 0.0, rho_out) * 2.0 * kPi / n);
    }
  } else {
    const double toward = std::atan2(-eta, -xi);
    const double sin_alpha = radius / d;
    const auto rule = gauss_legendre(64);
    const int panels = 40;
    for (int p = 0; p < panels; ++p) {
      for (std::size_t k = 0; k < rule.nodes.size(); ++k) {
        const double psi = 0.5 * kPi * (-1.0 + (2.0 * p + 1.0 + rule.nodes[k]) / panels);
        const double weight = rule.weights[k] * 0.5 * kPi / panels;
        const double sin_beta = sin_alpha * std::sin(psi);
        const double cos_beta = std::sqrt(1.0 - sin_beta * sin_beta);
        const double half_chord = radius * std::cos(psi);
        const double jacobian = sin_alpha * std::cos(psi) / cos_beta;
        add(weight * jacobian *
            radial(toward + std::asin(sin_beta), d * cos_beta - half_chord, d * cos_beta + half_chord));
      }
    }
  }
  return disc.c0 * (sum + compensation) / (kPi * std::sqrt(a * b));
}

TEST(DiscSource2D, AgreesWithPolarIntegralForSharpAndWideSpreading) {
  // sqrt(4 D_L t) / R from 0.02 (panels and chord restriction at work) to 4, isotropic and 10:1,
  // at points inside, on and outside the rim. Measured worst difference 4.6e-15 absolute.
  for (const double ratio : {4.0, 0.4, 0.02}) {
    for (const double anisotropy : {1.0, 10.0}) {
      DiscSource2D disc;
      disc.velocity = Vec2(1.0, 0.5);  // oblique: D_L acts along U, not along x
      const double t = 10.0;
      disc.d_long = ratio * ratio * disc.radius * disc.radius / (4.0 * t);
      disc.d_trans = disc.d_long / anisotropy;
      const Vec2 along = disc.velocity.normalized();
      const Vec2 across(-along.y(), along.x());
      double worst = 0.0;
      for (const double xi : {0.0, 20.0, -49.0, 50.5, 80.0, -150.0}) {
        for (const double eta : {0.0, 30.0, -45.0, 70.0}) {
          const Vec2 p = disc.centre_at(t) + xi * along + eta * across;
          const double expected = polar_reference(disc, xi, eta, t);
          worst = std::max(worst, std::abs(disc.concentration(p.x(), p.y(), t) - expected));
        }
      }
      EXPECT_LT(worst, 2e-14) << "ratio " << ratio << ", anisotropy " << anisotropy;
    }
  }
}

TEST(DiscSource2D, PeakAtTheAdvectedCentre) {
  // Isotropic: C(centre) = c0 (1 - exp(-R^2 / (4 D t))) [formulation §9.4].
  const auto disc = reference_case(false, false);
  for (const double t : {50.0, 120.0, 200.0, 300.0}) {
    const Vec2 c = disc.centre_at(t);
    EXPECT_NEAR(c.x(), 200.0 + 2.9 * t, 1e-12);
    const double peak = disc.concentration(c.x(), c.y(), t);
    EXPECT_NEAR(peak, -std::expm1(-2500.0 / (4.0e4 * t)), 1e-15) << t;
    for (const Vec2& step : {Vec2(10.0, 0.0), Vec2(-10.0, 0.0), Vec2(0.0, 10.0), Vec2(0.0, -10.0)}) {
      EXPECT_LT(disc.concentration(c.x() + step.x(), c.y() + step.y(), t), peak);
    }
  }
}

TEST(DiscSource2D, LimitsWithoutDiffusion) {
  DiscSource2D disc;
  disc.d_long = disc.d_trans = 0.0;
  const double t = 100.0;  // centre at (490, 200)
  EXPECT_EQ(disc.concentration(490.0, 200.0, t), 1.0);
  EXPECT_EQ(disc.concentration(539.9, 200.0, t), 1.0);
  EXPECT_EQ(disc.concentration(540.0, 200.0, t), 1.0);  // on the rim
  EXPECT_EQ(disc.concentration(540.1, 200.0, t), 0.0);
  EXPECT_EQ(disc.concentration(490.0, 260.0, t), 0.0);
  disc.domain = DiscDomain::kChannel;
  EXPECT_EQ(disc.concentration(490.0, 249.0, t), 1.0);
  // t = 0 is the initial disc whatever D is.
  const DiscSource2D diffusing;
  EXPECT_EQ(diffusing.concentration(200.0, 200.0, 0.0), 1.0);
  EXPECT_EQ(diffusing.concentration(260.0, 200.0, 0.0), 0.0);

  // D_T = 0 < D_L: each chord spreads along the flow only, C = erf difference over the chord.
  DiscSource2D streak;
  streak.d_trans = 0.0;
  streak.d_long = 100.0;
  const double s = std::sqrt(4.0 * 100.0 * t);
  const double w = std::sqrt(2500.0 - 30.0 * 30.0);
  EXPECT_NEAR(streak.concentration(500.0, 230.0, t),
              0.5 * (std::erf((10.0 + w) / s) - std::erf((10.0 - w) / s)), 1e-15);
  EXPECT_EQ(streak.concentration(500.0, 251.0, t), 0.0);
  // ... and it is the limit of a small D_T.
  streak.d_trans = 1e-10;
  EXPECT_NEAR(streak.concentration(500.0, 230.0, t),
              0.5 * (std::erf((10.0 + w) / s) - std::erf((10.0 - w) / s)), 1e-10);  // measured 2e-12
}

TEST(DiscSource2D, RejectsUnsupportedSetups) {
  DiscSource2D disc;
  disc.d_long = 0.0;
  EXPECT_THROW(disc.concentration(0.0, 0.0, 1.0), std::invalid_argument);
  DiscSource2D negative;
  negative.d_trans = -1.0;
  EXPECT_THROW(negative.concentration(0.0, 0.0, 1.0), std::invalid_argument);
  DiscSource2D outside = reference_case(false, true);
  outside.centre = Vec2(200.0, 380.0);
  EXPECT_THROW(outside.concentration(0.0, 0.0, 1.0), std::invalid_argument);
  DiscSource2D oblique = reference_case(false, true);
  oblique.velocity = Vec2(2.9, 0.1);
  EXPECT_THROW(oblique.concentration(0.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(channel_kernel(1.0, 1.0, 0.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(channel_kernel(1.0, 1.0, 4.0, 1.0, 0.0), std::invalid_argument);
}

TEST(ChannelKernel, ImagesAndCosinesAgreeAndConserveMass) {
  // Both sums are exact; measured worst difference 1.4e-16 (3e-15 relative), over D t / W^2
  // from 1e-3 (many modes) to 3 (many images), and unit mass to 4e-15.
  const double width = 400.0;
  const auto rule = gauss_legendre(96);
  for (const double dt_over_w2 : {1e-3, 1e-2, 0.1, 1.0, 3.0}) {
    const double diffusivity = dt_over_w2 * width * width;  // with t = 1
    for (const double y_source : {0.0, 37.0, 200.0, 399.0}) {
      for (const double y : {0.0, 1.0, 150.0, 400.0}) {
        const double images = channel_kernel(y, y_source, width, diffusivity, 1.0, ChannelSeries::kImages);
        const double cosines = channel_kernel(y, y_source, width, diffusivity, 1.0, ChannelSeries::kCosine);
        const double scale = std::max(images, 1.0 / width);
        EXPECT_NEAR(images, cosines, 1e-14 * scale) << dt_over_w2 << " " << y_source << " " << y;
        EXPECT_NEAR(channel_kernel(y, y_source, width, diffusivity, 1.0), images, 1e-14 * scale);
      }
      // The walls reflect: the kernel integrates to 1 over the channel (composite Gauss-Legendre,
      // 16 panels, enough for the narrowest case sqrt(4 D t) = 25 m).
      double mass = 0.0;
      for (int p = 0; p < 16; ++p) {
        for (std::size_t k = 0; k < rule.nodes.size(); ++k) {
          const double y = width * (p + 0.5 + 0.5 * rule.nodes[k]) / 16.0;
          mass += rule.weights[k] * 0.5 * width / 16.0 *
                  channel_kernel(y, y_source, width, diffusivity, 1.0);
        }
      }
      EXPECT_NEAR(mass, 1.0, 1e-13) << dt_over_w2 << " " << y_source;
    }
  }
}

TEST(DiscSource2D, ChannelWallsReflect) {
  for (const bool anisotropic : {false, true}) {
    const auto channel = reference_case(anisotropic, true);
    auto free_plane = reference_case(anisotropic, false);
    // Before the spreading reaches a wall (sqrt(4 D t) = 14 m, walls 150 m from the rim) the
    // channel and the free plane agree.
    auto early = channel;
    early.d_long = early.d_trans = 50.0;
    free_plane.d_long = free_plane.d_trans = 50.0;
    for (const double y : {150.0, 200.0, 262.0}) {
      EXPECT_NEAR(early.concentration(203.0, y, 1.0), free_plane.concentration(203.0, y, 1.0), 1e-15);
    }
    // No flux through the walls: C is even about y = 0 and y = W, so the one-sided difference
    // is O(dy^2). Measured |dC/dy| <= 1.6e-14 m^-1 at both walls (C ~ 5e-3).
    const double t = 50.0;
    for (const double x : {100.0, 345.0, 800.0}) {
      const double dy = 1e-3;
      const double bottom = (channel.concentration(x, dy, t) - channel.concentration(x, 0.0, t)) / dy;
      const double top = (channel.concentration(x, 400.0, t) - channel.concentration(x, 400.0 - dy, t)) / dy;
      EXPECT_LT(std::abs(bottom), 1e-12) << x;
      EXPECT_LT(std::abs(top), 1e-12) << x;
      EXPECT_DOUBLE_EQ(channel.concentration(x, -5.0, t), channel.concentration(x, 5.0, t));
    }
  }
}

TEST(DiscSource2D, ChannelConservesMass) {
  // integral of C over the channel (x over +-9 sqrt(4 D_L t) around the centre, where the profile
  // has decayed to 1e-35) = c0 pi R^2. Composite Gauss-Legendre, 8 x 24 nodes in x, 24 in y.
  // Measured relative error 2.5e-15.
  const auto rule = gauss_legendre(24);
  for (const bool anisotropic : {false, true}) {
    const auto disc = reference_case(anisotropic, true);
    const double t = 50.0;
    const double half_length = 9.0 * std::sqrt(4.0 * disc.d_long * t);
    const double x_centre = disc.centre_at(t).x();
    double mass = 0.0;
    const int panels = 8;
    for (int p = 0; p < panels; ++p) {
      for (std::size_t i = 0; i < rule.nodes.size(); ++i) {
        const double x = x_centre + half_length * (-1.0 + (2.0 * p + 1.0 + rule.nodes[i]) / panels);
        const double wx = rule.weights[i] * half_length / panels;
        for (std::size_t j = 0; j < rule.nodes.size(); ++j) {
          const double y = 200.0 * (1.0 + rule.nodes[j]);
          mass += wx * rule.weights[j] * 200.0 * disc.concentration(x, y, t);
        }
      }
    }
    EXPECT_NEAR(mass, disc.mass(), 1e-12 * disc.mass()) << anisotropic;
  }
}

}  // namespace
