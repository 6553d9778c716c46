// SPH shallow-water operators: ghosts and neighbours, density/h by Newton-Raphson, accelerations.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sphflood/boundaries/buffer_zone.hpp"
#include "sphflood/boundaries/mirror_walls.hpp"
#include "sphflood/boundaries/periodic.hpp"
#include "sphflood/boundaries/virtual_walls.hpp"
#include "sphflood/neighbors/cell_grid.hpp"
#include "sphflood/neighbors/neighbor_list.hpp"
#include "sphflood/particles/fluid_particles.hpp"
#include "sphflood/swe/pair_loop.hpp"
#include "sphflood/terrain/bed.hpp"
#include "sphflood/terrain/bed_line.hpp"

namespace sphflood::swe {

// The stabilisation term Pi_ij of formulation §2.3, chosen by name.
enum class Stabilisation {
  kLaxFriedrichs,  // "lax_friedrichs": Ata & Soulaimani (2005), the SWE-SPHysics default
  kMonaghan,       // "monaghan": Monaghan (1994) artificial viscosity, linear term
  kNone,           // "none": no stabilisation (tests only)
};
Stabilisation stabilisation_from_name(const std::string& name);
std::string to_string(Stabilisation s);

// How the depth-gradient ("pressure") part of the internal force is discretised.
enum class PressureForm {
  // "variational": the symmetric grad-h form of Rodriguez-Paz & Bonet (formulation §2.2);
  // conserves momentum exactly, the best choice for bores on a flat bed.
  kVariational,
  // "balanced": g grad(eta) by the corrected gradient sum_j V_j (eta_j - eta_i) L_i grad W_ij,
  // eta = d + b, with the bed terms rewritten accordingly (formulation §10.2 remedy): a flat
  // surface gives exactly zero force whatever the bed, so a lake at rest stays at rest.
  kBalanced,
  // "blended": per particle, the balanced acceleration in still and slow water and the
  // variational one in fast water, mixed by the local Froude number (blend_weight): exactly the
  // balanced form where the water is at rest, the variational form's robustness in violent flows.
  kBlended,
  // "auto": variational on a flat bed, balanced otherwise (default).
  kAuto,
};

// Weight of the variational acceleration in the blended form at Froude number |v| / sqrt(g d):
// 0 up to Fr_full / 4, a smoothstep up to 1 at Fr_full. Exactly 0 in slow water, so that the
// round-off motion of a lake at rest never brings in the variational form's residual (a
// weight (Fr / Fr_full)^2 let thin shore particles stir themselves up to 2e-3 m/s).
double blend_weight(double froude, double froude_full);
PressureForm pressure_form_from_name(const std::string& name);

// Which momentum equation the bed enters.
enum class BedModel {
  // "classical": the depth-averaged shallow-water equations, Dv/Dt = -g grad(d + b) - S_f,
  // which the exact solutions, TELEMAC, HEC-RAS and Iber all solve. Default.
  kClassical,
  // "bed_following": formulation §2.2, the particle constrained to the bed surface
  // [Rodriguez-Paz & Bonet 2005; SWE-SPHysics]: -[(g + v.K.v - t.grad b)/(1 + |grad b|^2)]
  // grad b with the curvature K. It differs from the classical equations by O(|grad b|^2):
  // on the SWASHES Thacker case (slopes up to 0.3) it leaves E1(h) = 0.020 after one period
  // at a/dx = 30 and 60 alike, where the classical form gives 0.0024 and 0.0017.
  kBedFollowing,
};
BedModel bed_model_from_name(const std::string& name);

struct SweParameters {
  int dim = 2;                     // 1 or 2
  double kappa = 1.2;              // h0 = kappa dx of the fluid lattice [formulation §1.3]
  double nr_tolerance = 1e-3;      // |R| / rho at which Newton-Raphson stops [formulation §1.4]
  int nr_max_iterations = 50;
  int nr_every = 1;                // full solve every this many steps, predictor in between
  Stabilisation stabilisation = Stabilisation::kLaxFriedrichs;
  bool muscl = true;               // MUSCL reconstruction with minmod for Pi_ij [§2.4]
  PressureForm pressure = PressureForm::kBlended;
  BedModel bed_model = BedModel::kClassical;
  double monaghan_alpha = 2.0;
  double blend_froude = 1.0;       // Fr at which the blended form is wholly variational
  double friction_depth_min = 0.001;  // m, depth floor in Manning friction [§2.2]
  double h_removal_factor = 100.0;    // remove particles with h > factor h0 [§2.6]
  double search_margin = 1.3;         // neighbour candidates within 2 margin h (NR reuses them)
  // h_i >= h_floor h0_i. With h = h0 (rho0/rho)^(1/d) a particle seeded in 1 mm of water at a
  // shore (tiny rho0) that is swept into 1 m of water would get h = 0.03 h0, see almost no
  // neighbours and blow up (measured on the sample reservoir's dam break: speeds of 400 m/s
  // at the front). Where the floor holds, rho is the plain summation at h = h_floor h0.
  double h_floor = 0.5;
  // Pairs closer than clumping_guard * (h_i + h_j) / 2 repel (forces_impl); 0 turns it off.
  double clumping_guard = 0.4;
  // The scatter density rho_i = sum_j m_j W(r_ij, h_j), iterated as a fixed point, instead of
  // the gather form's Newton-Raphson [formulation §1.4, §6.1]: for particles of unequal h side by
  // side, as after splitting (the integrator turns it on with refinement).
  bool scatter_density = false;
  // Keep, from the force pass, the candidates within either support of every fluid row
  // (support_pairs()): pollutant diffusion works on the same pairs and need not find them again.
  bool keep_within = false;
};

// Wall-clock seconds the solver has spent in each phase since construction or reset_times()
// (steady_clock around every public call; `sphflood bench` reports them as shares).
struct SolverTimes {
  double neighbours = 0.0;  // prepare(): ghosts, reordering, cell grid, neighbour lists; rebuilds
  double density = 0.0;     // predictor, Newton-Raphson, alpha/Omega, ghost states
  double forces = 0.0;      // MUSCL and surface gradients, accelerations
};

// Adds the seconds between its construction and destruction to `sink`.
class PhaseTimer {
 public:
  explicit PhaseTimer(double& sink) : sink_(sink), start_(std::chrono::steady_clock::now()) {}
  ~PhaseTimer() { sink_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  PhaseTimer(const PhaseTimer&) = delete;
  PhaseTimer& operator=(const PhaseTimer&) = delete;

 private:
  double& sink_;
  std::chrono::steady_clock::time_point start_;
};

struct DensityStats {
  int iterations = 0;        // largest number of Newton-Raphson passes of any particle
  std::size_t fallbacks = 0; // particles that switched to the fixed-point safeguard
  bool rebuilt = false;      // the candidate lists had to be rebuilt (h grew past the margin)
};

// Works on one FluidParticles set. The first `fluid_count()` entries are fluid; the solver
// appends wall and periodic ghosts after them (same arrays, one index space, so the pair loops
// need no branches) and removes them again in `strip_ghosts`.
class SweSolver {
 public:
  // `bed` drives 2-D runs, `line` 1-D runs; either may be null (flat bed, no bed terms).
  SweSolver(SweParameters parameters, boundaries::MirrorWalls walls,
            const terrain::BedSampler* bed, const terrain::BedLine* line = nullptr);

  const SweParameters& parameters() const { return p_; }
  std::size_t fluid_count() const { return n_fluid_; }
  std::size_t ghost_count() const { return ghost_source_.size(); }

  // Walls along polylines by modified virtual boundary particles [formulation §4.1]: every
  // fluid particle near a wall gets its own ghosts (two per virtual particle in reach), which
  // enter its density, alpha, gradients and forces with its own h_i and full weights.
  void set_virtual_walls(const boundaries::VirtualWalls* walls, boundaries::WallSlip slip) {
    virtual_walls_ = walls;
    virtual_slip_ = slip;
    wall_clearance_.clear();
  }
  std::size_t virtual_ghost_count() const { return vghosts_.size(); }

  // Periodic axes (boundaries/periodic.hpp). A fluid particle within 2 margin h_max of a
  // periodic side gets the image translated by +-L (velocity unchanged); combined with the
  // other axis' transforms {identity, mirror at either wall, +-L} every combination except
  // identity x identity is added, so a particle in a periodic channel's corner gets the
  // periodic, the mirror and the periodic-mirror image. Throws InputError if an axis has both
  // a wall and periodicity, if y is periodic in a 1-D run, or if the box is invalid. The
  // fluid positions must lie in [lo, hi) at every prepare() (boundaries::wrap keeps them
  // there); prepare() throws InputError otherwise and when a period is shorter than the
  // reach 2 margin h_max (images of images would be needed).
  void set_periodic(const boundaries::PeriodicBox& box);

  // Open-boundary buffer zones [formulation §4.2] (null or empty: none, no work). Their
  // particles become rows after the ghosts at every prepare(), with their own prescribed state
  // (refresh_ghosts copies the zones' current states in): they enter the fluid's density,
  // alpha, MUSCL gradients and forces as neighbours (h = kappa dx, Omega = 1) but obey no
  // equation themselves; row_source is -1 for them (no MUSCL reconstruction from them, no
  // diffusive flux). The zones must not change their particle count between prepare() and
  // strip_ghosts(); they must outlive the solver.
  void set_buffer_zones(const std::vector<boundaries::BufferZone>* zones) { buffer_zones_ = zones; }
  std::size_t buffer_row_count() const { return n_buffer_rows_; }
  const boundaries::PeriodicBox& periodic() const { return periodic_; }

  // eta^2 = (0.1 h_max)^2 of Pi_ij, from the largest initial smoothing length [§2.3].
  void set_reference_h(double h_max) { eta2_ = 0.01 * h_max * h_max; }

  // Removes ghosts, adds the ghosts of the current fluid positions, builds the cell grid and
  // the neighbour candidates (symmetric, radius 2 margin h). Optionally reorders the fluid
  // particles by cell first (memory locality).
  void prepare(particles::FluidParticles& f, bool reorder);
  void strip_ghosts(particles::FluidParticles& f);

  // rho^(0) = rho (1 + dt psi), h^(0) = h (1 - dt psi / d)  [§1.4 predictor]
  void predict_density(particles::FluidParticles& f, double dt);
  // Newton-Raphson on rho_i = sum_j m_j W(r_ij, h_i), h_i = h0 (rho0/rho)^(1/d) [§1.4], then
  // alpha and Omega with the final h [§1.5], depth, and ghost states.
  DensityStats solve_density(particles::FluidParticles& f);
  // Only alpha/Omega, depth and ghosts for the predicted rho, h (steps without NR).
  void finish_density(particles::FluidParticles& f);

  // Bed elevation, Manning n, gradient and curvature at every fluid particle [§3]. Returns the
  // number of particles outside the bed cloud (they are flagged in `outside_bed`).
  std::size_t sample_bed(particles::FluidParticles& f);
  const std::vector<std::uint8_t>& outside_bed() const { return outside_bed_; }

  // Accelerations without friction (ax, ay) and the continuity rate psi, from x, v_full, rho,
  // h, Omega [§2.2, §2.5]; MUSCL gradients first when enabled.
  void compute_accelerations(particles::FluidParticles& f);

  // Largest smoothing length and wave-speed time-step bound: min_i min(h_i, h_b) / (|v|+c).
  double cfl_time_scale(const particles::FluidParticles& f) const;
  // The fluid particle that sets cfl_time_scale (for diagnoses).
  std::size_t cfl_limiting_particle(const particles::FluidParticles& f) const;

  const SolverTimes& times() const { return times_; }
  void reset_times() { times_ = {}; }

  // The current neighbour candidates (CSR over all rows, fluid first), for other operators
  // that work on the same pairs (pollutant diffusion).
  std::span<const std::size_t> neighbour_offsets() const { return offsets_; }
  std::span<const neighbors::Index> neighbour_pairs() const { return pairs_; }

  // For every row (fluid and ghosts, size f.size() after prepare) the fluid index whose state
  // that row carries as a real neighbour: i for fluid row i, the source for a pure periodic
  // image (a translation of a real particle), -1 for a ghost that involves a mirror (a wall:
  // no diffusive flux through it, no MUSCL reconstruction from it). Valid from prepare() to
  // the next strip_ghosts()/prepare(); refresh_ghosts() does not change it.
  std::span<const std::int32_t> row_source() const { return row_source_; }
  // Ghost k (row fluid_count() + k) is an image of fluid row ghost_source()[k] and carries its h.
  std::span<const std::uint32_t> ghost_source() const { return ghost_source_; }

  // With keep_within, after compute_accelerations(): the fluid rows' candidates within either
  // support and their mean kernel-gradient factors (SupportPairsView, swe/pair_loop.hpp), in
  // candidate order at the slots of neighbour_offsets(). The counts are empty without
  // keep_within and from prepare() to the next compute_accelerations() (the positions may have
  // changed).
  SupportPairsView support_pairs() const { return support_pairs_.view(); }

  // A lower bound on the distance from (x, y) to every virtual wall particle: the distance that
  // the last ghost walk made for row i recorded from the point it walked from, less the distance
  // from that point to (x, y) (the triangle inequality; it holds whichever particle the record
  // is now, only more loosely after a reorder); 0 where nothing is known.
  double wall_distance_at_least(std::size_t i, double x, double y) const {
    if (i >= wall_clearance_.size()) return 0.0;
    const WallClearance& c = wall_clearance_[i];
    const double moved = std::hypot(x - c.x, y - c.y);
    return std::isnan(moved) ? 0.0 : std::max(0.0, std::sqrt(c.r2) - moved);  // NaN: never walked
  }

  // Copies the fluid state (rho, h, Omega, depth, velocities, C, bed) into the ghost rows.
  void refresh_ghosts(particles::FluidParticles& f);

 private:
  template <int Dim> DensityStats solve_density_impl(particles::FluidParticles& f);
  template <int Dim> DensityStats solve_density_scatter_impl(particles::FluidParticles& f);
  template <int Dim> void alpha_impl(particles::FluidParticles& f, bool only_stale);
  template <int Dim> void gradients_impl(const particles::FluidParticles& f);
  template <int Dim> void forces_impl(particles::FluidParticles& f);
  template <int Dim> class GradientPass;  // swe/gradients.cpp
  template <int Dim> class ForcePass;     // swe/forces.cpp
  // What the pair layer's filters read of the particles and the neighbour lists.
  PairInputs pair_inputs(const particles::FluidParticles& f) const;
  template <int Dim> void row_terms_impl(const particles::FluidParticles& f);
  // Mirror and periodic ghosts (rows after the fluid): the reach, the checks of a periodic
  // layout, the list of images in particle order, then their rows.
  void add_ghosts(particles::FluidParticles& f);
  void check_periodic_layout(const particles::FluidParticles& f, double reach) const;
  void list_ghost_images(const particles::FluidParticles& f, double reach);
  void place_ghosts(particles::FluidParticles& f);
  void add_buffer_rows(particles::FluidParticles& f);
  void refresh_buffer_rows(particles::FluidParticles& f);
  void generate_virtual_ghosts(const particles::FluidParticles& f);
  void build_neighbours(const particles::FluidParticles& f);

  SweParameters p_;
  boundaries::MirrorWalls walls_;
  boundaries::PeriodicBox periodic_;
  const terrain::BedSampler* bed_;
  const terrain::BedLine* line_;
  bool flat_bed_ = true;
  double eta2_ = 0.0;
  std::size_t n_fluid_ = 0;

  // Ghost k (row n_fluid_ + k) is the image of fluid `ghost_source_[k]`:
  // x' = ax + sx x, y' = ay + sy y, with velocity signs sx, sy (free slip) or -1 (no slip, for
  // images that involve a mirror). A sign of -1 on either axis marks a mirror; a pure periodic
  // image has sx = sy = +1 and ax or ay = +-L.
  std::vector<std::uint32_t> ghost_source_;
  std::vector<double> ghost_ax_, ghost_ay_;
  std::vector<signed char> ghost_sx_, ghost_sy_;
  std::vector<std::int32_t> row_source_;  // see row_source()
  std::vector<std::size_t> block_start_;   // add_ghosts: first ghost of each thread's block
  const std::vector<boundaries::BufferZone>* buffer_zones_ = nullptr;
  std::size_t n_buffer_rows_ = 0;  // rows after the ghosts: the active buffer particles, zone by zone
  std::vector<std::uint32_t> buffer_row_particle_;  // per buffer row: its particle in its zone
  std::vector<std::size_t> buffer_zone_rows_;        // buffer rows per zone

  const boundaries::VirtualWalls* virtual_walls_ = nullptr;
  boundaries::WallSlip virtual_slip_ = boundaries::WallSlip::kFreeSlip;
  boundaries::GhostBuffer vghosts_;            // private ghosts of fluid particle i:
  std::vector<std::size_t> vghost_offsets_;    // vghosts_[vghost_offsets_[i] .. [i + 1])
  // Per fluid particle: where its last walk for virtual ghosts was and the squared distance to
  // the nearest virtual particle it found (see generate_virtual_ghosts).
  struct WallClearance {
    double x, y, r2;
  };
  std::vector<WallClearance> wall_clearance_;
  std::vector<boundaries::GhostBuffer> block_ghosts_;  // generate_virtual_ghosts' per-block scratch

  neighbors::CellGrid grid_;
  neighbors::NeighborList list_;
  std::vector<double> search_h_;            // h used to build the candidate lists
  std::span<const std::size_t> offsets_;    // candidates of particle i: pairs_[offsets_[i]..[i+1])
  std::span<const neighbors::Index> pairs_;
  SupportPairs support_pairs_;              // see support_pairs()

  std::vector<double> grad_u_, grad_v_;     // MUSCL velocity gradients, Dim components each
  std::vector<double> grad_eta_;            // g-free surface gradient (balanced form)
  std::vector<double> kernel_sum_;          // sum_j V_j grad_i W_ij, Dim components (blended form)
  std::vector<std::uint8_t> unsupported_;   // 1: too few neighbours for a corrected gradient (blended)
  // Per row (fluid and ghosts), from row_terms_impl: 1/h, sigma / h^(d+1), m / rho,
  // sqrt(g d) + |v|, g / (2 rho_w Omega) (0 when balanced).
  std::vector<double> inv_h_, dw_scale_, volume_, speed_, pressure_;
  bool balanced_ = false;  // g grad eta from grad_eta_, no depth term in the pair sums
  bool blended_ = false;   // both forms, mixed per particle by blend_weight
  std::vector<std::uint8_t> outside_bed_;
  std::vector<double> scratch_;
  std::size_t unconverged_ = 0;  // particles of the last Newton-Raphson solve that did not converge
  // Per fluid particle: the last Newton-Raphson solve converged with no private wall ghosts,
  // so it set Omega and the depth from alpha at the final h (alpha_impl may skip it).
  std::vector<std::uint8_t> alpha_current_;
  std::vector<double> scatter_next_;  // the scatter density's next iterate (kept: no allocation per step)
  SolverTimes times_;
};

}  // namespace sphflood::swe
