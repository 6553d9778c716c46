// Buffer zone of one open boundary: lattice, Shepard interior states, Riemann-invariant buffer states, motion and exchange [formulation §4.2].
#include "sphflood/boundaries/buffer_zone.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::boundaries {

BufferZone::BufferZone(OpenBoundary boundary, double spacing, double kappa, int dim, double t0,
                       double initial_depth, bool wet_line)
    : b_(std::move(boundary)), dx_(spacing), kappa_(kappa), dim_(dim), t_(t0) {
  if (dim_ != 1 && dim_ != 2) throw InputError("open boundary: dimension must be 1 or 2");
  if (!(dx_ > 0.0)) throw InputError("open boundary \"" + b_.name + "\": the particle spacing must be positive");
  columns_ = dim_ == 1 ? 1 : std::max(1, static_cast<int>(std::lround(b_.length() / dx_)));
  dy_ = b_.length() / columns_;
  lattice_sum_ = dim_ == 1 ? kernels::lattice_sum<1>(kappa_) : kernels::lattice_sum<2>(kappa_);
  // The first state: boundary data against an interior already in that state (imposed depth,
  // or `initial_depth`, and the imposed flow); the first update_states replaces it.
  const ImposedState bc = b_.imposed(t0);
  const double d0 = bc.depth == bc.depth ? bc.depth : initial_depth;
  const double u0 = bc.velocity == bc.velocity ? bc.velocity
                    : bc.unit_discharge == bc.unit_discharge ? bc.unit_discharge / d0 : 0.0;
  const BufferState s = buffer_state(bc, InteriorState{d0, u0, 0.0});
  const double c = b_.kind == OpenBoundaryKind::kInflow ? b_.inflow_concentration(t0) : 0.0;
  for (int m = 0; m < columns_; ++m)
    for (int k = 1; k <= b_.layers; ++k)
      add_buffer(-(k - 0.5) * dx_, dim_ == 1 ? 0.5 * b_.length() : (m + 0.5) * dy_, s.depth, s.u_n, s.u_t, c,
                 lattice_mass(s.depth), 1.0, wet_line || !b_.free_outflow());
  line_flux_ = s.depth * s.u_n * b_.length();
}

double BufferZone::lattice_mass(double depth) const {
  return kWaterDensity * depth * (dim_ == 1 ? dx_ : dx_ * dy_) / lattice_sum_;
}

void BufferZone::add_buffer(double xn, double yt, double depth, double u_n, double u_t, double conc, double mass,
                            double omega, bool active) {
  const Vec2 g = b_.global(xn, yt);
  p_.x.push_back(g.x());
  p_.y.push_back(dim_ == 1 ? 0.0 : g.y());
  p_.mass.push_back(mass);
  p_.depth.push_back(depth);
  p_.u_n.push_back(u_n);
  p_.u_t.push_back(u_t);
  p_.conc.push_back(conc);
  p_.omega.push_back(omega);
  p_.active.push_back(active ? 1 : 0);
  interior_omega_.push_back(omega);
  interior_d_.push_back(depth);
  interior_un_.push_back(u_n);
  interior_ut_.push_back(u_t);
  interior_c_.push_back(conc);
}

namespace {

// Shepard interpolation of (d, u_n, u_t, C) at `x` from the fluid candidates with h_o.
template <int Dim>
bool shepard(const particles::FluidParticles& f, const std::vector<std::size_t>& near, const Vec2& x,
             double h_o, const Vec2& n, const Vec2& t, double (&out)[5]) {
  using K = kernels::CubicSpline<Dim>;
  double w_sum = 0.0, d = 0.0, un = 0.0, ut = 0.0, c = 0.0, om = 0.0;
  for (const std::size_t j : near) {
    const double dx = x.x() - f.x[j], dy = Dim == 2 ? x.y() - f.y[j] : 0.0;
    const double r = std::sqrt(dx * dx + dy * dy);
    if (r >= 2.0 * h_o) continue;
    const double w = f.mass[j] / f.rho[j] * K::value(r, h_o);
    const Vec2 v(f.u_full[j], Dim == 2 ? f.v_full[j] : 0.0);
    w_sum += w;
    d += w * f.depth[j];
    un += w * v.dot(n);
    ut += w * v.dot(t);
    c += w * f.conc[j];
    om += w * f.omega[j];
  }
  if (!(w_sum > 0.0)) return false;
  out[0] = d / w_sum, out[1] = un / w_sum, out[2] = ut / w_sum, out[3] = c / w_sum, out[4] = om / w_sum;
  return true;
}

}  // namespace

void BufferZone::update_states(const particles::FluidParticles& f, std::size_t n_fluid, double t,
                               SubcriticalInvariant invariant) {
  t_ = t;
  const double h_o = 2.0 * kappa_ * dx_;  // the interpolation length of §4.2, twice the fluid h
  const Vec2 n = b_.normal(), tg = b_.tangent();
  // Candidates: fluid within 2 h_o of the strip (a brute-force pass over the fluid; the strip
  // is thin, so the Shepard sums below stay cheap).
  std::vector<std::size_t> near;
  const double reach = 2.0 * h_o;
  for (std::size_t j = 0; j < n_fluid; ++j) {
    const Vec2 p = b_.local(Vec2(f.x[j], dim_ == 2 ? f.y[j] : 0.0));
    if (p.x() > reach || p.x() < -width() - reach) continue;
    if (dim_ == 2 && (p.y() < -reach || p.y() > b_.length() + reach)) continue;
    near.push_back(j);
  }
  const ImposedState bc = b_.imposed(t);
  const bool inflow = b_.kind == OpenBoundaryKind::kInflow;
  const double c_in = inflow ? b_.inflow_concentration(t) : 0.0;
  double flux = 0.0, froude = 0.0;
  long super = 0;
  for (std::size_t o = 0; o < p_.size(); ++o) {
    double s[5];
    const Vec2 x(p_.x[o], p_.y[o]);
    const bool found = dim_ == 1 ? shepard<1>(f, near, x, h_o, n, tg, s) : shepard<2>(f, near, x, h_o, n, tg, s);
    if (found) interior_d_[o] = s[0], interior_un_[o] = s[1], interior_ut_[o] = s[2], interior_c_[o] = s[3], interior_omega_[o] = s[4];
    p_.active[o] = found || !b_.free_outflow();
    BufferState b = buffer_state(bc, InteriorState{interior_d_[o], interior_un_[o], interior_ut_[o]}, invariant);
    // A free outflow knows no water outside: where the interior flows back towards the domain
    // (a bore reflected from the DEM edge beside the line), its buffer stands still like a wall
    // instead of carrying the interior's depth in, which fed a real valley its own flood back.
    if (b_.free_outflow() && b.u_n > 0.0) b.u_n = 0.0;
    p_.depth[o] = b.depth;
    p_.u_n[o] = b.u_n;
    p_.u_t[o] = b.u_t;
    p_.conc[o] = inflow ? c_in : interior_c_[o];
    p_.omega[o] = interior_omega_[o];
    flux += b.depth * b.u_n;
    froude += b.froude;
    if (b.regime == FlowRegime::kSupercritical) ++super;
  }
  const double count = static_cast<double>(std::max<std::size_t>(p_.size(), 1));
  line_flux_ = flux / count * b_.length();
  ledger_.froude = froude / count;
  // The boundary's regime is the majority of its particles' (they agree away from transients).
  ledger_.regime = 2 * super > static_cast<long>(p_.size()) ? FlowRegime::kSupercritical : FlowRegime::kSubcritical;
  if (ledger_.regime == FlowRegime::kSupercritical)
    ++ledger_.supercritical_updates;
  else
    ++ledger_.subcritical_updates;
}

void BufferZone::move(double dt) {
  const Vec2 n = b_.normal();
  if (!b_.discharge || !(dt > 0.0)) {
    for (std::size_t o = 0; o < p_.size(); ++o) {
      p_.x[o] += dt * p_.u_n[o] * n.x();
      if (dim_ == 2) p_.y[o] += dt * p_.u_n[o] * n.y();
    }
    ledger_.line_volume += dt * line_flux_;
    return;
  }
  // A discharge is imposed: the buffer advances with u = q_bar / d, q_bar the mean of q(t) over
  // the step, so that it carries the hydrograph's exact integral. The states' u = q(t_n) / d
  // would integrate q by the left rectangle rule (measured 2.2 m^3 short of 1375 m^3 on a
  // rising and falling hydrograph with 0.45 s steps).
  const double q_bar = b_.imposed_volume(t_, t_ + dt) / (dt * b_.length());
  double flux = 0.0;
  for (std::size_t o = 0; o < p_.size(); ++o) {
    const double u = p_.depth[o] > 0.0 ? q_bar / p_.depth[o] : p_.u_n[o];
    p_.x[o] += dt * u * n.x();
    if (dim_ == 2) p_.y[o] += dt * u * n.y();
    flux += p_.depth[o] * u;
  }
  const double count = static_cast<double>(std::max<std::size_t>(p_.size(), 1));
  ledger_.line_volume += dt * flux / count * b_.length();
}

std::size_t BufferZone::exchange(particles::FluidParticles& f, std::size_t n_fluid, std::vector<std::uint8_t>& keep) {
  absorb_fluid(f, n_fluid, keep);
  keep.resize(n_fluid);
  ColumnRears rear;
  const std::size_t appended = release_crossed(f, rear);
  refill_columns(rear);
  keep.resize(f.size(), 1);  // the new fluid rows stay
  return appended;
}

// 1. Fluid particles in the strip leave the fluid; they join the buffer where there is room.
void BufferZone::absorb_fluid(const particles::FluidParticles& f, std::size_t n_fluid,
                              std::vector<std::uint8_t>& keep) {
  const Vec2 n = b_.normal(), tg = b_.tangent();
  const double w = width();
  for (std::size_t i = 0; i < n_fluid; ++i) {
    if (!keep[i]) continue;
    const Vec2 xi(f.x[i], dim_ == 2 ? f.y[i] : 0.0);
    if (!b_.in_buffer(xi, w, dim_)) continue;
    keep[i] = 0;
    ledger_.volume_out += f.mass[i] / kWaterDensity;
    ledger_.pollutant_out += f.mass[i] / kWaterDensity * f.conc[i];
    ++ledger_.particles_out;
    double closest = std::numeric_limits<double>::infinity();
    for (std::size_t o = 0; o < p_.size(); ++o)
      closest = std::min(closest, std::hypot(p_.x[o] - xi.x(), dim_ == 2 ? p_.y[o] - xi.y() : 0.0));
    if (closest < 0.5 * dx_) continue;
    const Vec2 local = b_.local(xi);
    const Vec2 v(f.u_full[i], dim_ == 2 ? f.v_full[i] : 0.0);
    add_buffer(local.x(), dim_ == 1 ? 0.5 * b_.length() : local.y(), f.depth[i], v.dot(n), v.dot(tg), f.conc[i],
               f.mass[i], f.omega[i]);
  }
}

// 2. Buffer particles that crossed the line become fluid; those beyond the strip go; `rear`
// gets each column's last remaining particle.
std::size_t BufferZone::release_crossed(particles::FluidParticles& f, ColumnRears& rear) {
  const Vec2 n = b_.normal(), tg = b_.tangent();
  const double w = width();
  const auto columns = static_cast<std::size_t>(columns_);
  rear.x.assign(columns, std::numeric_limits<double>::infinity());
  rear.depth.assign(columns, 0.0);
  rear.un.assign(columns, 0.0);
  rear.omega.assign(columns, 1.0);
  rear.active.assign(columns, b_.free_outflow() ? 0 : 1);
  std::size_t appended = 0, kept = 0;
  for (std::size_t o = 0; o < p_.size(); ++o) {
    const Vec2 local = b_.local(Vec2(p_.x[o], p_.y[o]));
    if (local.x() >= 0.0) {
      const Vec2 v = p_.u_n[o] * n + p_.u_t[o] * tg;
      const double rho = kWaterDensity * p_.depth[o];
      f.add(p_.x[o], dim_ == 2 ? p_.y[o] : 0.0, p_.mass[o], rho, kappa_ * dx_, p_.conc[o]);
      const std::size_t i = f.size() - 1;
      f.u[i] = f.u_full[i] = v.x();
      f.v[i] = f.v_full[i] = dim_ == 2 ? v.y() : 0.0;
      f.rho[i] = rho;
      f.depth[i] = p_.depth[o];
      f.h[i] = kappa_ * dx_;
      f.omega[i] = p_.omega[o];
      ledger_.volume_in += p_.mass[o] / kWaterDensity;
      ledger_.pollutant_in += p_.mass[o] / kWaterDensity * p_.conc[o];
      ++ledger_.particles_in;
      ++appended;
      continue;
    }
    if (local.x() < -w) continue;
    const auto m = static_cast<std::size_t>(
        dim_ == 1 ? 0 : std::clamp(static_cast<int>(std::floor(local.y() / dy_)), 0, columns_ - 1));
    if (local.x() < rear.x[m])
      rear.x[m] = local.x(), rear.depth[m] = p_.depth[o], rear.un[m] = p_.u_n[o], rear.omega[m] = p_.omega[o],
      rear.active[m] = p_.active[o];
    keep_buffer_particle(o, kept++);
  }
  for (auto* a : {&p_.x, &p_.y, &p_.mass, &p_.depth, &p_.u_n, &p_.u_t, &p_.conc, &p_.omega, &interior_d_,
                  &interior_un_, &interior_ut_, &interior_c_, &interior_omega_})
    a->resize(kept);
  p_.active.resize(kept);
  return appended;
}

// Buffer particle `from` moves down to slot `to` (to <= from) of the compacted buffer.
void BufferZone::keep_buffer_particle(std::size_t from, std::size_t to) {
  const std::size_t o = from, k = to;
  p_.x[k] = p_.x[o], p_.y[k] = p_.y[o], p_.mass[k] = p_.mass[o], p_.depth[k] = p_.depth[o];
  p_.u_n[k] = p_.u_n[o], p_.u_t[k] = p_.u_t[o], p_.conc[k] = p_.conc[o], p_.omega[k] = p_.omega[o];
  p_.active[k] = p_.active[o];
  interior_omega_[k] = interior_omega_[o];
  interior_d_[k] = interior_d_[o], interior_un_[k] = interior_un_[o];
  interior_ut_[k] = interior_ut_[o], interior_c_[k] = interior_c_[o];
}

// 3. Refill: a column whose last particle is more than one spacing inside the strip's rear gets
// new particles behind it, one spacing apart, with the state of its current last one (an empty
// column starts at the line). The next update_states sets their states properly.
void BufferZone::refill_columns(const ColumnRears& rear) {
  const double w = width();
  const ImposedState bc = b_.imposed(t_);
  const double c_in = b_.kind == OpenBoundaryKind::kInflow ? b_.inflow_concentration(t_) : 0.0;
  for (int m = 0; m < columns_; ++m) {
    const auto mm = static_cast<std::size_t>(m);
    double x_last = rear.x[mm];
    double depth = rear.depth[mm], un = rear.un[mm], om = rear.omega[mm];
    if (!std::isfinite(x_last)) {
      x_last = 0.5 * dx_;  // the next one lands at -dx/2
      depth = bc.depth == bc.depth ? bc.depth : (interior_d_.empty() ? 1.0 : interior_d_.front());
    }
    const double yt = dim_ == 1 ? 0.5 * b_.length() : (m + 0.5) * dy_;
    while (x_last - dx_ >= -w) {
      x_last -= dx_;
      add_buffer(x_last, yt, depth, un, 0.0, b_.kind == OpenBoundaryKind::kInflow ? c_in : 0.0, lattice_mass(depth), om,
                 rear.active[mm] != 0);
    }
  }
}

double BufferZone::cfl_time_scale() const {
  double speed = 0.0;
  for (std::size_t o = 0; o < p_.size(); ++o)
    if (p_.active[o]) speed = std::max(speed, std::hypot(p_.u_n[o], p_.u_t[o]) + std::sqrt(kGravity * p_.depth[o]));
  return speed > 0.0 ? smoothing_length() / speed : std::numeric_limits<double>::infinity();
}

void BufferZone::save(StateRecord& r, const std::string& prefix) const {
  const std::pair<const char*, const std::vector<double>*> arrays[] = {
      {"x", &p_.x},           {"y", &p_.y},
      {"mass", &p_.mass},     {"depth", &p_.depth},
      {"u_n", &p_.u_n},       {"u_t", &p_.u_t},
      {"conc", &p_.conc},     {"omega", &p_.omega},
      {"interior_d", &interior_d_}, {"interior_un", &interior_un_},
      {"interior_ut", &interior_ut_}, {"interior_c", &interior_c_},
      {"interior_omega", &interior_omega_}};
  for (const auto& [name, a] : arrays) r.arrays[prefix + name] = *a;
  r.integers[prefix + "active"].assign(p_.active.begin(), p_.active.end());
  const auto& l = ledger_;
  const std::pair<const char*, double> values[] = {
      {"ledger/volume_in", l.volume_in},         {"ledger/volume_out", l.volume_out},
      {"ledger/pollutant_in", l.pollutant_in},   {"ledger/pollutant_out", l.pollutant_out},
      {"ledger/line_volume", l.line_volume},     {"ledger/froude", l.froude},
      {"line_flux", line_flux_},                 {"t", t_}};
  for (const auto& [name, v] : values) r.scalars[prefix + name] = v;
  const std::pair<const char*, std::int64_t> counts[] = {
      {"ledger/particles_in", l.particles_in},
      {"ledger/particles_out", l.particles_out},
      {"ledger/subcritical_updates", l.subcritical_updates},
      {"ledger/supercritical_updates", l.supercritical_updates},
      {"ledger/regime", static_cast<std::int64_t>(l.regime)},
      {"columns", columns_}};
  for (const auto& [name, v] : counts) r.integers[prefix + name] = {v};
}

void BufferZone::restore(const StateRecord& r, const std::string& prefix) {
  if (r.integer(prefix + "columns") != columns_)
    throw InputError("checkpoint: open boundary '" + b_.name + "' has another number of buffer columns than this run");
  std::pair<const char*, std::vector<double>*> arrays[] = {
      {"x", &p_.x},           {"y", &p_.y},
      {"mass", &p_.mass},     {"depth", &p_.depth},
      {"u_n", &p_.u_n},       {"u_t", &p_.u_t},
      {"conc", &p_.conc},     {"omega", &p_.omega},
      {"interior_d", &interior_d_}, {"interior_un", &interior_un_},
      {"interior_ut", &interior_ut_}, {"interior_c", &interior_c_},
      {"interior_omega", &interior_omega_}};
  // x first: every other array has its length.
  for (auto& [name, a] : arrays) *a = r.array(prefix + name, a == &p_.x ? StateRecord::kAnyLength : p_.x.size());
  const auto& active = r.integer_list(prefix + "active", p_.size());
  p_.active.assign(active.begin(), active.end());
  auto& l = ledger_;
  l.volume_in = r.scalar(prefix + "ledger/volume_in");
  l.volume_out = r.scalar(prefix + "ledger/volume_out");
  l.pollutant_in = r.scalar(prefix + "ledger/pollutant_in");
  l.pollutant_out = r.scalar(prefix + "ledger/pollutant_out");
  l.line_volume = r.scalar(prefix + "ledger/line_volume");
  l.froude = r.scalar(prefix + "ledger/froude");
  line_flux_ = r.scalar(prefix + "line_flux");
  t_ = r.scalar(prefix + "t");
  l.particles_in = r.integer(prefix + "ledger/particles_in");
  l.particles_out = r.integer(prefix + "ledger/particles_out");
  l.subcritical_updates = r.integer(prefix + "ledger/subcritical_updates");
  l.supercritical_updates = r.integer(prefix + "ledger/supercritical_updates");
  l.regime = static_cast<FlowRegime>(r.integer(prefix + "ledger/regime"));
}

}  // namespace sphflood::boundaries
