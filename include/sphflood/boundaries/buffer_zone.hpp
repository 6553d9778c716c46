// Buffer zone of one open boundary: the buffer particles, their Riemann-invariant states, motion, and the fluid/buffer exchange with its ledger [formulation §4.2].
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "sphflood/boundaries/open_boundary.hpp"
#include "sphflood/core/state_record.hpp"
#include "sphflood/particles/fluid_particles.hpp"

namespace sphflood::boundaries {

// Buffer particles, structure of arrays. Positions in local coordinates of the run; u_n, u_t in
// the boundary's frame (u_n > 0 into the domain).
struct BufferParticles {
  std::vector<double> x, y, mass, depth, u_n, u_t, conc;
  // Omega of the grad-h term, interpolated from the interior: a buffer row then weighs in the
  // pair force exactly as the fluid particle it stands for (Omega_o = 1 of §4.2 leaves a net
  // force on the first fluid layers, measured 0.4 % in u and 0.75 % in d at the 1-D inflow).
  std::vector<double> omega;
  // 1 where the particle stands for water. A free outflow's particle with no interior water in
  // reach is 0 (dormant): the solver leaves it out, so a dry line is no column of still water
  // for the arriving flood to run against.
  std::vector<std::uint8_t> active;
  std::size_t size() const { return x.size(); }
};

// What crossed the line over the run so far.
struct BoundaryLedger {
  // Water that became fluid (in) or stopped being fluid (out): m^3 (m^2 in 1-D), from the
  // particle masses, so that sum over boundaries of (in - out) is the change of the domain's
  // water to round-off.
  double volume_in = 0.0, volume_out = 0.0;
  double pollutant_in = 0.0, pollutant_out = 0.0;  // kg, carried by those particles
  long particles_in = 0, particles_out = 0;
  // The boundary's own flux, integral of d_o u_o over the line and the steps, u_o the buffer's
  // motion (the state's u_n, or q_bar / d_o with a discharge imposed, q_bar its mean over the
  // step, which makes it the hydrograph's exact integral): what the boundary delivered, which
  // the particle exchange follows with a lag of at most the buffer strip.
  double line_volume = 0.0;
  long subcritical_updates = 0, supercritical_updates = 0;  // regime of each state update
  FlowRegime regime = FlowRegime::kSubcritical;             // of the last update
  double froude = 0.0;  // mean local Froude number of the last update
};

// One open boundary's buffer zone. The buffer lattice has `layers` rows at
// x' = -(k - 1/2) dx_o, k = 1..layers, and N = round(L / dx_o) columns at y' = (m - 1/2) L / N
// (one column in 1-D); every buffer particle has mass rho_w d dx_o^dim / S_dim(kappa), the
// lattice-sum mass that makes the summation density give d on a uniform lattice.
class BufferZone {
 public:
  // `spacing` is the fluid spacing dx (m), `kappa` = h0 / dx; the initial buffer state is the
  // boundary data at t0 against an interior already in the imposed state (the imposed depth, or
  // `initial_depth` where none is imposed).
  // A free outflow on a line with no water yet (`wet_line` false) starts dormant (see
  // BufferParticles::active); on a wet line it starts active, as every other boundary does.
  BufferZone(OpenBoundary boundary, double spacing, double kappa, int dim, double t0, double initial_depth,
             bool wet_line = true);

  const OpenBoundary& boundary() const { return b_; }
  const BufferParticles& particles() const { return p_; }
  const BoundaryLedger& ledger() const { return ledger_; }
  double spacing() const { return dx_; }
  double smoothing_length() const { return kappa_ * dx_; }  // h of a buffer particle as neighbour
  double width() const { return b_.layers * dx_; }
  // h / max(|u| + sqrt(g d)) over the buffer particles (inf when none move): the CFL scale of
  // the water about to enter, which also sets the step while the domain is still dry.
  double cfl_time_scale() const;

  // Checkpoints: the buffer particles, the last interior states, the ledger and the clock under
  // keys `prefix`..., so that a restored zone continues bit for bit. restore() expects a zone
  // built from the same boundary, spacing and kappa (InputError for missing keys or another
  // column count).
  void save(StateRecord& r, const std::string& prefix) const;
  void restore(const StateRecord& r, const std::string& prefix);

  // Interior state at every buffer particle by Shepard interpolation from the fluid rows
  // [0, n_fluid) with h_o = 2 kappa dx_o [§4.2] (no fluid in reach: the particle keeps its
  // previous interior), then its state by buffer_state (Riemann invariants, regime per particle
  // from the local Froude number, recorded in the ledger). Inflow buffers carry the inflow
  // concentration at t, outflow buffers the interpolated interior C (zero gradient).
  void update_states(const particles::FluidParticles& f, std::size_t n_fluid, double t,
                     SubcriticalInvariant invariant = SubcriticalInvariant::kCharacteristic);

  // Moves the buffer particles along the normal by dt u_n [§4.2: tangential motion zeroed] -
  // with a discharge imposed by dt q_bar / d, q_bar = the hydrograph's mean over [t, t + dt] -
  // and adds the step's line volume to the ledger.
  void move(double dt);

  // The exchange after the fluid drift [§4.2]: buffer particles that crossed into the domain
  // (x' > 0) are appended to `f` as fluid particles (mass kept, h0 = kappa dx, rho0 = rho_w d,
  // velocity u_n n + u_t t, C carried); fluid particles in [0, n_fluid) found in the strip
  // (-width <= x' < 0, 0 <= y' <= L) are marked keep[i] = 0 (the caller compacts) and become
  // buffer particles unless one is closer than 0.5 dx_o; buffer particles beyond -width are
  // dropped; every column is refilled behind its last particle so that it spans the strip.
  // `keep` (size n_fluid on entry) is extended with 1 for the appended rows, ready for
  // FluidParticles::compact. Returns the number of fluid particles appended.
  std::size_t exchange(particles::FluidParticles& f, std::size_t n_fluid, std::vector<std::uint8_t>& keep);

 private:
  // Per buffer column: its last particle's normal coordinate and state (exchange's scratch).
  struct ColumnRears {
    std::vector<double> x, depth, un, omega;
    std::vector<std::uint8_t> active;
  };
  void absorb_fluid(const particles::FluidParticles& f, std::size_t n_fluid, std::vector<std::uint8_t>& keep);
  std::size_t release_crossed(particles::FluidParticles& f, ColumnRears& rear);
  void keep_buffer_particle(std::size_t from, std::size_t to);
  void refill_columns(const ColumnRears& rear);
  double lattice_mass(double depth) const;
  void add_buffer(double xn, double yt, double depth, double u_n, double u_t, double conc, double mass, double omega,
                  bool active = true);

  OpenBoundary b_;
  double dx_ = 0.0;       // buffer spacing along the normal (the fluid spacing)
  double dy_ = 0.0;       // column width L / N (2-D)
  double kappa_ = 1.2;
  int dim_ = 2;
  int columns_ = 1;
  double lattice_sum_ = 1.0;
  BufferParticles p_;
  std::vector<double> interior_d_, interior_un_, interior_ut_, interior_c_, interior_omega_;  // last Shepard values
  BoundaryLedger ledger_;
  double line_flux_ = 0.0;  // d_o u_n,o integrated over the line at the last update, m^3/s
  double t_ = 0.0;
};

}  // namespace sphflood::boundaries
