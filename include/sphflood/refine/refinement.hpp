// Adaptive resolution: particle splitting and merging with exact conservation [formulation §6].
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <span>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "sphflood/core/types.hpp"
#include "sphflood/neighbors/cell_grid.hpp"
#include "sphflood/neighbors/neighbor_list.hpp"
#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/transport/sources.hpp"

namespace sphflood::refine {

// The size of a particle. A hexagon daughter keeps a large h (alpha h of its parent, formulation
// §6.1) although it carries a seventh of the mass, so h itself does not say how finely the water
// is resolved: every criterion below compares the *equivalent smoothing length*
//   h_eq,i = kappa sqrt(A_i),   A_i = m_i / rho_i   (the particle's area, §6.1),  kappa = h0 / dx,
// the h that a never-split particle of that area has (h = kappa sqrt(m / rho), formulation
// §1.3). For a never-split particle h_eq = h (to the mass calibration, ~1e-3). A square split
// halves h_eq, a hexagon split divides it by ~2.4 (centre daughter: sqrt(0.179) = 0.42), so a
// daughter is not split again until its area has grown 4 (5.6) times, and no criterion cascades.
inline constexpr double kKappa = 1.2;  // the default fluid.kappa
double equivalent_h(const particles::FluidParticles& f, std::size_t i, double kappa = kKappa);

// The daughter patterns.
//  - kSquare4: four daughters of a quarter of the mass each, on the corners of the
//    parent's lattice cell at (+-s/4, +-s/4), s = h / kappa the parent's spacing, with h / 2.
//    The daughters are the parent scaled by one half: a particle of a square lattice becomes
//    the four particles of the lattice of half the spacing in its cell, so a whole lattice
//    split at once keeps every SPH density sum (and with it every depth and force) exactly,
//    and no daughter lands on a neighbour's. [After the refinement of a regular lattice into
//    its sub-cells, as in the adaptive particle refinement of Feldman & Bonet 2007, IJNME
//    72:295, whose daughter masses minimise the change of the density field.]
//  - kHexagon7 (default): the pattern of formulation §6.1 [SWE-SPHysics refinement_2D.f; Vacondio, Rogers
//    & Stansby 2012, IJNMF 69:1377]: a centre daughter and six on a hexagon of radius epsilon h,
//    with alpha h.
//  - kAuto: the square where the parent is still (|v| <= kStillSpeed), the hexagon where it
//    moves. The square fits the lattice a lake is seeded on, and the density fit
//    (refine::fit_density) mends its edge, where its h / 2 daughters change the scatter density
//    of both sides by up to 25 %; in moving water the fit has no still surface to restore and
//    the square's edge piles water up (a cylindrical dam break at 4 m stops), while the hexagon
//    (h 0.9 h, the parent's density field nearly kept) stays stable. The fitted surface is at
//    rest under the balanced pressure form (a bed with relief), not under the variational one
//    (a flat bed: a half-split flat lake moved at 5.9e-2 m/s), and a scene run that splits
//    (tests/unit/refine/refine_run_test.cpp) piled water up at 19.6 s with it, so the hexagon
//    stays the default.
enum class SplitPattern { kSquare4, kHexagon7, kAuto };
SplitPattern split_pattern_from_name(const std::string& name);
std::string to_string(SplitPattern pattern);
inline constexpr int kSquareDaughters = 4;
// Water slower than this (m/s) is still: the auto pattern splits it into squares and the split
// is followed by the density fit.
inline constexpr double kStillSpeed = 0.01;
bool is_still(const particles::FluidParticles& f, std::size_t i);

// The §6 hexagon mass fractions do not sum to one (0.178705766141917 + 6 x 0.136882287617319 =
// 0.99999949); the vertex fraction is kept and the centre daughter takes the rest of the mass
// (m - 6 m_vertex), so that water mass is conserved to round-off (the centre fraction becomes
// 0.178706274296086).
inline constexpr double kVertexMassFraction = 0.136882287617319;
inline constexpr int kDaughters = 7;
// A daughter that would land closer than this fraction of its distance from the parent to
// another particle joins that particle instead (merge_particles), so that water, momentum and
// pollutant stay exact; a hexagon vertex whose mirror image across a wall would be nearer than
// the radius itself (the vertex nearer its image than its own centre) joins the centre daughter.
// Two particles that close sit inside the clumping guard's reach and would be pushed apart from
// rest: on a square lattice the hexagons of neighbouring parents put facing vertices 0.033 h
// apart. (Square daughters of lattice particles never come that close.)
inline constexpr double kCoincidence = 0.35;

// A zone where the water must be resolved at least as finely as `h_target` (m): inside
// `region` (local coordinates), particles with h_eq > h_target split.
struct RefinementZone {
  transport::Region region;
  double h_target = 0.0;  // m, > 0
};

// The global split criterion (zones act besides it; the smaller threshold wins).
enum class SplitCriterion {
  kNone,       // "none": only the zones split
  kRelative,   // "relative": h_eq > factor h_ref, h_ref = kappa sqrt(largest initial area m / rho0)
  kAbsolute,   // "absolute": h_eq > h_max
  kSpreading,  // "spreading": the relative threshold, only where the water is thin (d < shallowness h_eq)
};
SplitCriterion split_criterion_from_name(const std::string& name);
std::string to_string(SplitCriterion criterion);

struct RefinementSettings {
  bool enabled = false;
  double kappa = kKappa;  // the fluid's h0 / dx (fluid.kappa), which h_eq and the square pattern use
  SplitCriterion criterion = SplitCriterion::kRelative;  // a scene's default is kSpreading (refine.criterion)
  double factor = 1.5;   // relative criterion, > 1 (h_ref is the initial resolution)
  double h_max = std::numeric_limits<double>::infinity();  // m, absolute criterion
  // Spreading criterion: only a particle whose depth is below this fraction of its size h_eq
  // splits. d / h_eq is the shallowness of the water at the particle's own scale: a sheet that
  // has spread thin (d / h_eq ~ 1e-3 .. 1e-2 on a flood plain) is resolved only as finely as
  // its particles, while deep water (the reservoir and the breach, d / h_eq ~ 0.2 .. 5) is
  // already resolved below its depth, the scale below which the shallow-water equations carry
  // no more information; a split there perturbs the depth by a few per cent of a deep column,
  // metres of head (docs/decisions.md).
  double shallowness = 0.1;
  std::vector<RefinementZone> zones;
  // Only particles deeper than this split (d_min,ref of §6.1): splitting the last millimetres of
  // a front gains nothing and makes the thinnest, least stable particles.
  double depth_min = 0.01;  // m
  SplitPattern pattern = SplitPattern::kHexagon7;
  // kHexagon7 only: the hexagon radius epsilon h and the daughters' h = alpha h of the parent [§6.1].
  double epsilon = 0.4;
  double alpha = 0.9;
  // Merging (coalescing, §6.2): two particles that are each other's nearest neighbour, closer
  // than min(h_a, h_b), merge when the merged particle's h_eq stays <= merge_factor times the
  // split threshold at its position (outside every zone with no global criterion: <= h_ref, the
  // initial resolution). merge_factor <= 0.5 keeps merging from undoing a split (two fresh
  // daughters merge to h_eq >= sqrt(2 x 0.1369) = 0.523 of their parent's) and leaves a merged
  // particle room to grow 4 times in area before it splits again.
  bool merge = false;
  double merge_factor = 0.5;
  // After a split or merge in still water (patterns square4 and auto), fit the smoothing lengths
  // of the changed particles and of their neighbours so that every density within reach is what
  // it was (refine::fit_density): the split then leaves the water surface as it found it. Off
  // only to measure without it.
  bool fit_density = true;
  // Splitting stops, with one warning, when the fluid particles would exceed this count.
  std::size_t max_particles = 4'000'000;

  // Throws InputError (naming the refine.* key) for a value out of range.
  void validate() const;
};

// Counts of refinement events (each split adds 6 particles, each merge removes 1).
struct RefinementCounts {
  long splits = 0;
  long merges = 0;
  long refused = 0;  // splits not done because of max_particles
  long joined = 0;   // vertex daughters that joined a particle they would have landed on
  RefinementCounts& operator+=(const RefinementCounts& o) {
    splits += o.splits, merges += o.merges, refused += o.refused, joined += o.joined;
    return *this;
  }
};

// Splits particle i: i becomes the first daughter, the others are appended at the end of every
// array. Daughters copy every field of the parent (velocities u, v, u_full, v_full,
// accelerations, C, psi, bed) except x, y, mass, h and their own references h0 = h, rho0 = rho
// (rho = the parent's), so that h = h0 (rho0 / rho)^(1/2) holds at birth: the h floor
// (h >= 0.5 h0) and the removal rule (h > 100 h0) then act relative to the daughter's birth.
// Water mass sum m, momentum sum m v (both velocity arrays) and pollutant mass sum m C / rho_w
// are conserved to round-off. The pattern's axes follow (u_full, v_full) (x when |u|, |v| <=
// 1e-3 m/s, §6.1), so that a lattice at rest splits into its sub-lattice. 2-D only.
//
// Square (kSquare4): daughters at x_i + (s/4)(+-1, +-1) in the rotated frame, s = h_i / kappa,
// each m_i / 4 (exact in binary) and h_i / 2. Returns the first appended row.
std::size_t split_square(particles::FluidParticles& f, std::size_t i, double kappa = kKappa);
// The size H_i the hexagon scales with: min(h_i, h_eq,i). For a never-split particle H = h (§6.1
// as published; h <= h_eq within the mass calibration). A daughter keeps h = alpha H of its
// parent on a seventh of the mass, so its h is 2.1 (centre) to 2.4 (vertex) times its own
// h_eq, and scaling its own split by h would compound that at every generation (h 5.9, 14 times
// h_eq ...): on a flood plain granddaughters 0.03 m deep had h of 500-1000 m with 80 m of
// h_eq, their vertices were placed hundreds of metres away up the banks and a sheet was thrown
// 80 m above the head (docs/decisions.md). With H every generation is born like the first.
double hexagon_size(const particles::FluidParticles& f, std::size_t i, double kappa = kKappa);
// Hexagon (kHexagon7, §6.1): centre at the parent, vertex k at x_i + epsilon H_i (cos, sin)(theta
// + k pi / 3); vertex mass kVertexMassFraction m_i, centre the rest; every h alpha H_i.
std::size_t split_hexagon(particles::FluidParticles& f, std::size_t i, double epsilon, double alpha,
                          double kappa = kKappa);

// Merges particle b into particle a (b is left for the caller to remove) [§6.2]:
//   m = m_a + m_b; x, y, u, v, u_full, v_full, ax, ay, psi, C and the bed fields mass-weighted
//   (so sum m, sum m v and sum m C are conserved to round-off, and C stays within [C_a, C_b]);
//   h from the merged particle's own density contribution at x_M equal to the pair's:
//   m W(0, h) = m_a W(|x_M - x_a|, h_a) + m_b W(|x_M - x_b|, h_b);
//   rho = m / (A_a + A_b) (the area is conserved: a first guess for the density solve), and the
//   references rho0 = rho, h0 = h (consistent at birth, as for daughters). 2-D only.
void merge_particles(particles::FluidParticles& f, std::size_t a, std::size_t b);

// Whether the daughters of a particle at (x, y) may be placed within r of it (false near walls,
// outside the domain, near open boundaries).
using PlacementCheck = std::function<bool(double x, double y, double r)>;
// Distance from (x, y) to the nearest mirror wall (infinity where there is none).
using WallGap = std::function<double(double x, double y)>;

// Chooses and performs the splits and merges of one step on the fluid set `f` (every row is a
// fluid particle: ghosts stripped).
class Refiner {
 public:
  // `h_ref` is kappa sqrt(A_ref) with A_ref the largest initial particle area m / rho0 (m).
  // Throws InputError for invalid settings or dim != 2.
  Refiner(RefinementSettings settings, int dim, double h_ref);

  const RefinementSettings& settings() const { return s_; }
  double reference_h() const { return h_ref_; }
  // Split threshold on h_eq at p: the global criterion's and every zone's containing p, the
  // smallest (infinity where nothing asks for refinement).
  double split_threshold(Vec2 p) const;
  // Whether particle i asks to split: deeper than depth_min, and h_eq above the threshold of
  // the zones containing it or, where the criterion allows it there, the global one (the
  // spreading criterion only for thin water; zones always).
  bool wants_split(const particles::FluidParticles& f, std::size_t i) const;
  // Largest h_eq a merged particle at p may have.
  double merge_limit(Vec2 p) const;

  // First the merges (pairs of mutual nearest neighbours that qualify; merged into the lower
  // index, the other removed), then the splits (every particle with h_eq above the threshold,
  // depth > depth_min and a placement that `can_place` accepts, in index order, until
  // max_particles). Deterministic: the same state gives the same result.
  // A daughter within kCoincidence of its distance from the parent of a particle already there
  // (one not split this step, or a daughter placed before it) joins that particle, and a hexagon
  // vertex whose image across a mirror wall (`wall_gap`) would be nearer than the radius joins
  // its centre. Square daughters are placed only where their images across the walls stay half a
  // daughter spacing away (`can_place` within 3/8 of the parent's spacing).
  RefinementCounts apply(particles::FluidParticles& f, const PlacementCheck& can_place, const WallGap& wall_gap = {});
  // After apply(), per row of `f`: 1 for a particle that apply() made or changed (daughters,
  // the parent's row, merged particles, particles a daughter joined), 0 for one it left alone.
  std::span<const std::uint8_t> changed_rows() const { return changed_; }

 private:
  std::size_t merge_step(particles::FluidParticles& f);
  void compact_all(particles::FluidParticles& f);
  // The pattern particle i splits into (kAuto: the hexagon unless it is still).
  bool uses_hexagon(const particles::FluidParticles& f, std::size_t i) const;
  // The size the pattern of particle i scales with (hexagon: hexagon_size; square: h).
  double pattern_size(const particles::FluidParticles& f, std::size_t i, bool hexagon) const;
  // Distance of the pattern's daughters from a parent of that size h (hexagon: the
  // vertices), and the reach `can_place` is asked for (square: 3/8 of the spacing h / kappa).
  double daughter_distance(double h, bool hexagon) const;
  double placement_reach(double h, bool hexagon) const;

  RefinementSettings s_;
  double h_ref_ = 0.0;
  bool warned_ = false;
  // Merge candidates and their search structures (kept to avoid allocations).
  std::vector<std::size_t> candidates_;
  std::vector<double> cx_, cy_, ch_;
  neighbors::CellGrid grid_;
  neighbors::NeighborList list_;
  std::vector<std::uint8_t> keep_, changed_;
  // Split candidates, and a cell hash of the particles near them for the joining test.
  std::vector<std::size_t> split_rows_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> cells_;
};

}  // namespace sphflood::refine
