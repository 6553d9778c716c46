// Water depth, speed and concentration from the particles at pixel centres and at gauge points.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/terrain/geo_reference.hpp"

namespace sphflood::io {

// The fluid particles as the samplers need them (local coordinates of the grid's origin).
struct ParticleFields {
  std::span<const double> x, y, mass, rho, h, h0, u, v, conc, bed;
  // Species 1, 2, ... of a run with several pollutants (conc is species 0); empty for one.
  std::vector<std::span<const double>> species = {};
};

// At a point p with bed elevation b(p) (from the DEM grid):
//   s(p)   = sum_j (m_j / rho_w) W(|p - x_j|, H_j)          (the SPH depth sum, unnormalised)
//   eta(p) = sum_j V_j (b_j + d_j) W / sum_j V_j W           (the water surface, Shepard)
//   f(p)   = sum_j V_j f_j W / sum_j V_j W,  V_j = m_j / rho_j   (f = |v|, u, v, C)
// with the support H_j = h0_j, the particle's seeding support, by default: an isolated particle
// at a wet/dry front whose h has grown cannot paint a wide disc, and a particle in a pile, whose
// h has shrunk, cannot narrow its kernel. On a flat bed its terms V_j d_j W = m_j W / rho_w do
// not grow with its depth, so one disturbed particle lifts the surface by at most w / (1 - w)
// times the depth around it, w its share of the weight (0.32 on a lattice with h = 1.2 dx; the
// test envelope_spike_test.cpp). The point is wet when s(p) reaches a tenth of
// the dry depth (a particle is near) and the surface stands at least dry_depth above the bed
// there; its depth is eta(p) - b(p). On a slope this keeps the water off the banks above the
// surface, which the raw SPH sum smears onto them. Shepard values are convex combinations of
// the particles' values, so 0 <= C(p) <= max_j C_j. Every sum runs over j in ascending order,
// whatever the number of threads, so the samples are the same bits for any thread count.
struct PointSample {
  bool wet = false;
  double depth = 0.0, speed = 0.0, conc = 0.0;  // m, m/s, kg/m^3
};

// How a pixel's water surface comes from the particles: the candidates that the envelope-*
// verify cases measure side by side (docs/decisions.md has the table that chose the default).
enum class SurfaceEstimate {
  kShepard,            // eta(p) as above with H_j = min(h_j, 2 h0_j) (the default until issue 27)
  kShepardFullH,       // the same with H_j = h_j
  kShepardReferenceH,  // the same with H_j = h0_j (the default)
  kShepardClampedH,    // the same with H_j = min(max(h_j, h0_j), 2 h0_j)
  kDepthSum,           // depth s(p) itself (not normalised), H_j = min(h_j, 2 h0_j); wet if s >= dry
};

// The forecast's estimate (grid and gauges), chosen against the exact envelopes.
inline constexpr SurfaceEstimate kDefaultSurfaceEstimate = SurfaceEstimate::kShepardReferenceH;

// The sampling support H_j of particle j (m) for the estimate.
inline double sampling_h(const ParticleFields& p, std::size_t j, SurfaceEstimate e = kDefaultSurfaceEstimate) {
  switch (e) {
    case SurfaceEstimate::kShepardFullH: return p.h[j];
    case SurfaceEstimate::kShepardReferenceH: return p.h0[j];
    case SurfaceEstimate::kShepardClampedH: return std::min(std::max(p.h[j], p.h0[j]), 2.0 * p.h0[j]);
    default: return std::min(p.h[j], 2.0 * p.h0[j]);
  }
}

// Samples every pixel centre of `grid`; buffers are reused between calls. Only the cells within
// some particle's support are touched: the grid is cut into row strips of about equal work, and
// each strip (one task) scatters, in ascending index, the particles whose support overlaps it.
// A cell not reached by the last sample is dry with zero fields; it is told by a stamp, so the
// cells of the sample before need no clearing pass. The weights are W = sigma / H^2 f(r / H)
// with r = sqrt(dx^2 + dy^2) and 1 / H once per particle (vectorised): the kernel up to
// round-off (sample_point keeps W(hypot(dx, dy), H)).
class GridSampler {
 public:
  // Called with the cells one strip reached, once they are sampled; the strips' cells are
  // disjoint and a call may run on any thread, in parallel with the others.
  using StripVisitor = std::function<void(std::span<const std::size_t> cells)>;

  // `bed` holds b at every pixel centre (NaN: never wet).
  GridSampler(const terrain::GeoReference& grid, std::vector<double> bed, double dry_depth,
              SurfaceEstimate estimate = kDefaultSurfaceEstimate);

  // What a sample sums besides depth, speed and C: the velocity components only where they are
  // written (the output rasters), not in the per-step envelopes.
  enum class Fields { kEnvelopes, kWithVelocity };

  void sample(const ParticleFields& p, const StripVisitor& visit = {}, Fields fields = Fields::kWithVelocity);

  const terrain::GeoReference& grid() const { return grid_; }
  std::size_t size() const { return depth_.size(); }
  bool wet(std::size_t k) const { return current(k) && wet_[k] != 0; }
  double depth(std::size_t k) const { return current(k) ? depth_[k] : 0.0; }
  double speed(std::size_t k) const { return current(k) ? speed_[k] : 0.0; }
  double conc(std::size_t k) const { return current(k) ? conc_[k] : 0.0; }
  // C of species s + 1 (ParticleFields::species[s]), the same Shepard average as conc.
  double species_conc(std::size_t s, std::size_t k) const { return current(k) ? species_conc_[s][k] : 0.0; }
  std::size_t species_count() const { return species_conc_.size(); }
  // The velocity components (m/s along the grid's x and y), Shepard averages like the speed;
  // zero unless the last sample had Fields::kWithVelocity.
  double u(std::size_t k) const { return current(k) && velocity_ ? u_[k] : 0.0; }
  double v(std::size_t k) const { return current(k) && velocity_ ? v_[k] : 0.0; }
  bool has_velocity() const { return velocity_; }

  // The cells the last sample() reached (a kernel weight > 0), by strip; every other cell is
  // dry. A strip's cells lie in its own rows, so strips can be processed in parallel.
  std::size_t strip_count() const { return reached_.size(); }
  std::span<const std::size_t> reached(std::size_t strip) const { return reached_[strip]; }

 private:
  // Particle j's pixel-centre box within its support and its sums' factors.
  struct Splat {
    int c0, c1, r0, r1;  // r0 > r1: reaches no pixel centre
    double x, y, h, water, volume, speed, u, v, conc, eta;
  };
  bool current(std::size_t k) const { return stamp_[k] == sample_count_; }
  void make_splats(const ParticleFields& p);
  void cut_strips(std::size_t strips);
  void collect_strip(std::size_t s);
  template <bool kVelocity>
  void scatter_strip(std::size_t s);
  template <bool kVelocity>
  void finish_cells(const std::vector<std::size_t>& reached);

  terrain::GeoReference grid_;
  std::vector<double> bed_;
  double dry_depth_;
  SurfaceEstimate estimate_;
  std::vector<double> depth_, weight_, surface_, speed_, u_, v_, conc_;
  std::vector<std::vector<double>> species_conc_;  // per species 1, 2, ..., like conc_
  std::vector<std::span<const double>> species_;   // the particles' species C of this sample
  std::vector<std::uint8_t> wet_;
  std::vector<std::uint32_t> stamp_;  // the sample that last reached the cell (0: none)
  std::uint32_t sample_count_ = 0;
  bool velocity_ = true;  // the last sample summed u and v
  std::vector<Splat> splats_;
  std::vector<std::array<int, 2>> box_rows_;          // per particle: r0, r1 of its box (compact copy)
  std::vector<double> row_work_;                      // cells in the boxes per row, then cumulative
  std::vector<int> strip_first_row_;                  // strip s: rows [first[s], first[s + 1])
  std::vector<std::vector<std::uint32_t>> strip_particles_;  // ascending index
  std::vector<std::vector<std::size_t>> reached_;
};

// The particles reaching a point, for gauges and receptors: runs of consecutive particles with
// the box that holds all their supports (2 H_j either way), built once per step. The particles
// are kept in cell order, so a run covers a small patch and a point meets few runs' boxes. The
// fields passed to build must stay alive while candidates are asked for.
class ParticleBins {
 public:
  void build(const ParticleFields& p);
  // Every particle whose support box holds q, ascending index, into `out` (cleared first).
  void candidates(Vec2 q, std::vector<std::uint32_t>& out) const;

 private:
  struct Box {
    double x0, x1, y0, y1;
  };
  std::span<const double> x_, y_;
  std::vector<double> reach_;  // 2 H_j, widened a little against rounding
  std::vector<Box> runs_;      // run r: particles [r kRun, (r + 1) kRun)
};

// One point with bed elevation `bed` (gauges) from the particles `near` (ascending indices
// that include every particle whose support reaches the point, e.g. ParticleBins::candidates).
PointSample sample_point(const ParticleFields& p, std::span<const std::uint32_t> near, Vec2 point_local,
                         double bed, double dry_depth);

}  // namespace sphflood::io
