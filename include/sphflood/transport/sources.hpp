// Pollutant sources: instantaneous releases and continuous mass rates over disc, polygon or raster
// regions, with an exact ledger of the mass injected [ANUGA anuga/operators/rate_operators.py].
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

#include "sphflood/core/state_record.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::transport {

// Every region lives in *local* solver coordinates (terrain::GeoReference::to_local).

// Closed disc |p - centre| <= radius. In 1-D runs (dim = 1) it is the interval
// [centre.x - radius, centre.x + radius], whatever centre.y is.
struct Disc {
  Vec2 centre{0.0, 0.0};  // m, local
  double radius = 0.0;    // m, > 0
};

// Simple or self-intersecting polygon, even-odd rule (a point is inside when a ray from it
// crosses the boundary an odd number of times; where a polygon overlaps itself twice the overlap
// is outside). Points on an edge or a vertex count as inside, as in ANUGA's
// inside_polygon(closed=True). In 1-D runs a particle is tested at (x, y) = (x, 0).
struct Polygon {
  std::vector<Vec2> vertices;  // m, local; >= 3, not repeated at the end (closing is implicit)
};

// Raster mask in the local frame: cell (i, j) covers [origin.x + i dx, origin.x + (i+1) dx) x
// [origin.y + j dy, origin.y + (j+1) dy), j = 0 the *southern* row (unlike GDAL's row order).
// A point is inside when its cell is flagged; points outside the grid are outside. The cells are
// half-open, so a point on a shared cell edge belongs to the cell east / north of it.
struct MaskGrid {
  Vec2 origin{0.0, 0.0};      // m, local lower-left corner of cell (0, 0)
  double dx = 0.0, dy = 0.0;  // m, > 0
  int nx = 0, ny = 0;
  std::vector<std::uint8_t> inside;  // nx * ny flags, index j * nx + i

  bool contains(Vec2 p) const;
  std::size_t inside_count() const;
};

// One of the three shapes, with the containment test the sources use.
class Region {
 public:
  Region(Disc disc);        // NOLINT(google-explicit-constructor): a shape is a region
  Region(Polygon polygon);  // NOLINT(google-explicit-constructor)
  Region(MaskGrid mask);    // NOLINT(google-explicit-constructor)

  // 2-D containment (a disc is a disc).
  bool contains(Vec2 p) const { return contains(p, 2); }
  // dim = 1: a disc is the interval [x - r, x + r]; polygon and mask as in 2-D.
  bool contains(Vec2 p, int dim) const;

  // Axis-aligned bounding box: min x, min y, max x, max y (m, local).
  std::array<double, 4> bounds() const;
  const std::variant<Disc, Polygon, MaskGrid>& shape() const { return shape_; }
  std::string describe() const;  // "disc centre (x, y) radius r", for messages (local frame)

 private:
  std::variant<Disc, Polygon, MaskGrid> shape_;
  std::array<double, 4> bounds_{};
};

enum class SourceKind {
  kInstantaneous,  // every fluid particle inside at t0 gets C += c0
  kContinuous,     // `rate` kg/s over [t0, t1], spread as one equal dC over the particles inside
};

// A named pollutant source. Build with instantaneous() or continuous(), which validate.
struct Source {
  std::string name;  // for messages and the ledger
  Region region;
  SourceKind kind = SourceKind::kInstantaneous;
  double c0 = 0.0;    // kg/m^3, instantaneous concentration increment
  double rate = 0.0;  // kg/s, continuous
  double t0 = 0.0;    // s, release time (instantaneous) or start (continuous)
  double t1 = 0.0;    // s, end (continuous; may be +inf: until the run ends)
  std::size_t species = 0;  // the pollutant species it releases (FluidParticles::concentration)

  // c0 >= 0, t0 >= 0, both finite; InputError naming the source otherwise.
  static Source instantaneous(std::string name, Region region, double c0, double t0 = 0.0);
  // rate >= 0 finite, 0 <= t0 <= t1 (t1 may be +inf); InputError naming the source otherwise.
  static Source continuous(std::string name, Region region, double rate, double t0, double t1);
};

// Mass bookkeeping of one source over the run.
struct SourceRecord {
  std::string name;
  double injected_kg = 0.0;      // sum_i m_i / rho_w * dC_i actually added
  double not_injected_kg = 0.0;  // continuous: rate x time while no fluid particle was inside
  double dry_time_s = 0.0;       // continuous: time with no fluid particle inside
  bool released = false;         // instantaneous: already applied (exactly once)
  bool dry_release = false;      // instantaneous: no fluid particle was inside at release
};

struct SourceLedger {
  double injected_kg = 0.0;              // sum over sources
  double not_injected_kg = 0.0;          // sum over sources (continuous only; see dry_release)
  std::vector<SourceRecord> per_source;  // same order as the sources
};

// What one apply() / apply_initial() call did.
struct SourceStep {
  double injected_kg = 0.0;
  double not_injected_kg = 0.0;
};

// A set of sources applied to the fluid particles between two times.
//
// Time convention: apply(t_begin, t_end) covers the interval (t_begin, t_end].
//  - continuous: dM = rate * |(t_begin, t_end] ∩ [t0, t1]| is added at the end of the interval,
//    to the particles inside at that moment, as dC = dM rho_w / sum_inside m_i (every particle
//    inside gets the same dC; pollutant mass of particle i is m_i / rho_w * C_i).
//  - instantaneous: applied exactly once, by the first call whose interval end reaches t0.
//    Call apply_initial(f, n, dim, t_start) once before the first step: it releases every
//    instantaneous source with t0 <= t_start, so a release at t0 = 0 acts on the initial state,
//    and apply(0, dt) never repeats it. A release found overdue by apply() (t0 <= t_begin,
//    apply_initial not called) is still applied, once, with a warning.
// A source with no fluid particle inside is "dry": its mass is not injected, the ledger says
// so, and sphflood::log warns once per source. Mass is computed from what was actually added,
// sum_i m_i / rho_w ((C_i + dC) - C_i), so the ledger matches the particles to round-off.
// Only rows i < n_fluid are touched (ghost rows follow). Serial: identical for any thread count.
class SourceSet {
 public:
  SourceSet() = default;
  explicit SourceSet(std::vector<Source> sources);

  void add(Source source);
  bool empty() const { return sources_.empty(); }
  std::size_t size() const { return sources_.size(); }
  const std::vector<Source>& sources() const { return sources_; }

  SourceStep apply_initial(particles::FluidParticles& f, std::size_t n_fluid, int dim,
                           double t_start = 0.0);
  SourceStep apply(particles::FluidParticles& f, std::size_t n_fluid, int dim, double t_begin,
                   double t_end);

  // Cumulative over every call so far.
  const SourceLedger& ledger() const { return ledger_; }

  // Checkpoint: the ledger and the release flags under `prefix`; restore() needs the same
  // sources in the same order (checked by count).
  void save(StateRecord& r, const std::string& prefix) const;
  void restore(const StateRecord& r, const std::string& prefix);

 private:
  // Adds dC of species s to every particle in inside_; returns the mass actually added (kg).
  double add_concentration(particles::FluidParticles& f, std::size_t s, double dc) const;
  // Fills inside_ with the fluid rows inside source k; returns sum of their masses.
  double collect_inside(const particles::FluidParticles& f, std::size_t n_fluid, int dim,
                        std::size_t k);
  void release(particles::FluidParticles& f, std::size_t n_fluid, int dim, std::size_t k, double t,
               SourceStep& step);
  void warn_dry(std::size_t k, double t);

  std::vector<Source> sources_;
  SourceLedger ledger_;
  std::vector<std::uint8_t> warned_dry_;
  std::vector<std::size_t> inside_;  // work array, reused across calls
};

}  // namespace sphflood::transport
