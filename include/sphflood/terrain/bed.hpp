// Bed particles on the DEM lattice and the sampler that gives elevation, slope and curvature anywhere.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/terrain/dem.hpp"

namespace sphflood::terrain {

// Manning roughness: either one value everywhere or one value per DEM cell.
struct Roughness {
  double constant = 0.03;        // s m^-1/3
  std::vector<double> per_cell;  // empty, or one value per DEM cell (same layout as Dem)
  std::string source = "constant";

  double at(std::size_t cell) const { return per_cell.empty() ? constant : per_cell[cell]; }
};

// One bed particle per valid DEM cell [formulation §3]: position = cell centre (local
// coordinates), elevation b_b, Manning n_b, area V_b = cell area, smoothing length
// h_b = kappa_b (dx + dy) / 2. The particles stay on the lattice, so neighbours are found by
// index arithmetic rather than a search.
class BedParticles {
 public:
  static constexpr double kDefaultKappa = 1.2;

  BedParticles(const Dem& dem, const Roughness& roughness, double kappa_b = kDefaultKappa);

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t count() const { return count_; }  // valid bed particles
  double area() const { return area_; }        // V_b, m^2
  double smoothing_length() const { return h_; }
  double kappa() const { return kappa_; }
  double spacing() const { return 0.5 * (std::abs(step_x_) + std::abs(step_y_)); }

  std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(col);
  }
  bool valid(int col, int row) const { return valid_[index(col, row)] != 0; }
  double elevation(int col, int row) const { return b_[index(col, row)]; }
  double manning(int col, int row) const { return n_[index(col, row)]; }
  // The per-cell arrays in lattice order (index(col, row)), for scans of a row of cells.
  const std::uint8_t* valid_data() const { return valid_.data(); }
  const double* elevation_data() const { return b_.data(); }
  const double* manning_data() const { return n_.data(); }
  Vec2 position(int col, int row) const {
    return Vec2(first_.x() + col * step_x_, first_.y() + row * step_y_);
  }

  // Range of lattice columns/rows whose particles can lie within distance `radius` of p
  // (clamped to the lattice; empty when first > last). Returns true when the clamp cut the
  // range (part of the box around p lies beyond the raster).
  bool cell_range(const Vec2& p, double radius, int& col0, int& col1, int& row0,
                  int& row1) const;

 private:
  int width_ = 0, height_ = 0;
  std::size_t count_ = 0;
  Vec2 first_{0.0, 0.0};         // local position of cell (0, 0)
  double step_x_ = 1.0, step_y_ = -1.0;  // signed lattice steps (gt[1], gt[5])
  double area_ = 1.0, h_ = 1.2, kappa_ = kDefaultKappa;
  std::vector<double> b_, n_;
  std::vector<std::uint8_t> valid_;
};

// What the bed looks like at one point.
struct BedSample {
  double elevation = 0.0;   // b, m
  double manning = 0.0;     // n, s m^-1/3 (Shepard-interpolated)
  Vec2 gradient{0.0, 0.0};  // grad b, m/m
  Mat2 curvature = Mat2::Zero();  // grad grad b, 1/m
  double shepard_sum = 0.0; // sum_b V_b W(r, h_b); 0 means outside the bed cloud
  int neighbours = 0;       // valid bed particles within support
  int order = 0;            // polynomial order actually fitted (2, 1, or 0)
  bool inside() const { return shepard_sum > 0.0; }
};

// How elevation, gradient and curvature are reconstructed from the bed particles.
enum class BedOperator {
  // Kernel-weighted quadratic least squares (moving least squares with the cubic-spline weights
  // V_b W(r, h_b)): reproduces a plane exactly everywhere, including next to nodata holes and the
  // raster edge, and a quadratic surface exactly wherever six or more bed particles are in reach.
  // Falls back to a linear, then a constant (Shepard) fit where the cloud is too thin. Default.
  kMls,
  // Formulation §3 literally (SWE-SPHysics): Shepard elevation, L-corrected kernel gradient of
  // the differences b_b - b_i, Espanol-Revenga curvature with eta^2. Kept to reproduce the
  // reference code; it is exact for a plane only where the Shepard sum is symmetric and its
  // curvature has an O(1) lattice error that does not converge at fixed kappa_b.
  kSph,
};

BedOperator bed_operator_from_name(const std::string& name);  // "mls" | "sph"; throws InputError
std::string to_string(BedOperator op);

class BedSampler {
 public:
  // eta_factor: the curvature regularisation eta = eta_factor * h_b of the kSph operator.
  explicit BedSampler(const BedParticles& bed, BedOperator op = BedOperator::kMls,
                      double eta_factor = 0.1);

  BedSample sample(const Vec2& p) const;
  const BedParticles& particles() const { return bed_; }
  BedOperator op() const { return op_; }

  // Whether MLS samples with a full support (every lattice position within reach on the
  // raster and valid) skip the fit's condition bound and solve it by 3 x 3 blocks (see the
  // constructor), and a switch to turn that off, for tests and benchmarks that compare the
  // two paths.
  bool full_support_shortcut() const { return full_support_good_; }
  void disable_full_support_shortcut() { full_support_good_ = false; }

 private:
  BedSample sample_mls(const Vec2& p) const;
  BedSample sample_sph(const Vec2& p) const;

  const BedParticles& bed_;
  BedOperator op_;
  double eta2_;
  bool full_support_good_ = false;
};

}  // namespace sphflood::terrain
