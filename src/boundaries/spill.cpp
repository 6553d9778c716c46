// Spills that bring their own liquid: lattice slots on the disc, particle release, settling.
#include "sphflood/boundaries/spill.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::boundaries {

namespace {
// A slot is taken by a particle closer than this many spacings (its own slot's particle, not
// its lattice neighbours at one spacing).
constexpr double kBlockRadius = 0.7;
constexpr double kRoundOff = 1e-12;
}  // namespace

double SpillRelease::owed_by(double t) const {
  if (t < start) return 0.0;
  if (!is_rate()) return volume;
  return rate * std::min(t - start, duration);
}

std::vector<Vec2> disc_slots(const Vec2& lower_left, double spacing, const Vec2& centre, double radius,
                             const std::function<bool(const Vec2&)>& valid) {
  struct Slot {
    double r2;
    long j, i;
    Vec2 p;
  };
  std::vector<Slot> found;
  const auto index = [&](double v, double lo) { return static_cast<long>(std::floor((v - lo) / spacing - 0.5)); };
  for (long j = index(centre.y() - radius, lower_left.y()); j <= index(centre.y() + radius, lower_left.y()) + 1; ++j)
    for (long i = index(centre.x() - radius, lower_left.x()); i <= index(centre.x() + radius, lower_left.x()) + 1; ++i) {
      const Vec2 p = lower_left + Vec2((static_cast<double>(i) + 0.5) * spacing, (static_cast<double>(j) + 0.5) * spacing);
      const double r2 = (p - centre).squaredNorm();
      if (r2 <= radius * radius && valid(p)) found.push_back({r2, j, i, p});
    }
  std::sort(found.begin(), found.end(), [](const Slot& a, const Slot& b) {
    return a.r2 != b.r2 ? a.r2 < b.r2 : (a.j != b.j ? a.j < b.j : a.i < b.i);
  });
  std::vector<Vec2> slots;
  slots.reserve(found.size());
  for (const auto& s : found) slots.push_back(s.p);
  return slots;
}

Spill::Spill(SpillRelease release, std::vector<Vec2> slots, double spacing, double kappa)
    : r_(std::move(release)),
      slots_(std::move(slots)),
      spacing_(spacing),
      kappa_(kappa),
      lattice_sum_(kernels::lattice_sum<2>(kappa)) {
  if (slots_.empty())
    throw InputError("spill '" + r_.name + "': its disc holds no point of the particle lattice on valid terrain");
  if (r_.is_rate()) {
    // The critical depth of the unit discharge leaving the rim, as a dry inflow line starts
    // from: the depth the released water will have where it leaves the disc.
    const double q = r_.rate / (2.0 * kPi * r_.radius);
    d_ref_ = std::cbrt(q * q / kGravity);
  } else {
    d_ref_ = r_.volume / (static_cast<double>(slots_.size()) * spacing_ * spacing_) * lattice_sum_;
  }
  v_ref_ = d_ref_ * spacing_ * spacing_ / lattice_sum_;
}

bool Spill::settled(double t) const { return !(r_.owed_by(t) - ledger_.volume_in > kRoundOff * r_.total()); }

double Spill::cfl_time_scale(double t) const {
  if (t > r_.end() && settled(t)) return std::numeric_limits<double>::infinity();
  return kappa_ * spacing_ / std::sqrt(kGravity * d_ref_);
}

// Slots with no fluid particle within kBlockRadius spacings, in slot order.
std::vector<std::size_t> Spill::free_slots(const particles::FluidParticles& f) const {
  std::vector<std::uint8_t> taken(slots_.size(), 0);
  const double block = kBlockRadius * spacing_;
  const double reach = r_.radius + block;
  for (std::size_t i = 0; i < f.size(); ++i) {
    const Vec2 p(f.x[i], f.y[i]);
    if (std::abs(p.x() - r_.centre.x()) > reach || std::abs(p.y() - r_.centre.y()) > reach) continue;
    for (std::size_t k = 0; k < slots_.size(); ++k)
      if (!taken[k] && (slots_[k] - p).squaredNorm() < block * block) taken[k] = 1;
  }
  std::vector<std::size_t> free;
  for (std::size_t k = 0; k < slots_.size(); ++k)
    if (!taken[k]) free.push_back(k);
  return free;
}

// One particle of `volume` m^3 at rest on a slot, with the C0 of the spill; its reference density
// is the one its mass gives on the lattice, h0 the run's kappa s.
void Spill::add_particle(particles::FluidParticles& f, const Vec2& at, double volume) {
  const double m = kWaterDensity * volume;
  f.add(at.x(), at.y(), m, m * lattice_sum_ / (spacing_ * spacing_), kappa_ * spacing_, r_.c0);
  ledger_.volume_in += volume;
  ledger_.pollutant_in += volume * r_.c0;
  ++ledger_.particles_in;
}

// Adds `volume` to the particles inside the disc in proportion to their mass, mixing C0 into
// their concentration; their reference density follows the mass. Nothing when none is inside.
void Spill::grow_inside(particles::FluidParticles& f, double volume) {
  std::vector<std::size_t> inside;
  double mass = 0.0;
  for (std::size_t i = 0; i < f.size(); ++i)
    if ((Vec2(f.x[i], f.y[i]) - r_.centre).squaredNorm() <= r_.radius * r_.radius) {
      inside.push_back(i);
      mass += f.mass[i];
    }
  if (inside.empty()) return;
  for (const std::size_t i : inside) {
    const double dm = kWaterDensity * volume * f.mass[i] / mass;
    const double m = f.mass[i] + dm;
    f.conc[i] = (f.mass[i] * f.conc[i] + dm * r_.c0) / m;
    // The other species are diluted by the clean liquid, their mass unchanged.
    for (auto& c : f.species_conc) c[i] = f.mass[i] * c[i] / m;
    f.rho0[i] *= m / f.mass[i];
    f.mass[i] = m;
    ledger_.volume_in += dm / kWaterDensity;
    ledger_.pollutant_in += dm / kWaterDensity * r_.c0;
    ledger_.grown_volume += dm / kWaterDensity;
  }
}

bool Spill::release_until(particles::FluidParticles& f, double t, bool settle) {
  double owed = r_.owed_by(t) - ledger_.volume_in;
  // The ledger's sums round: a remainder at their round-off is no liquid to release.
  if (!(owed > kRoundOff * r_.total())) return false;
  settle = settle || t >= r_.end();  // a volume spill is released whole, a rate spill at its end
  if (!settle && owed < v_ref_) return false;
  const std::vector<std::size_t> free = free_slots(f);
  const std::size_t before = f.size();
  const double grown_before = ledger_.grown_volume;
  bool congested = false;  // more whole particles owed than free slots: the disc is under water
  if (!r_.is_rate()) {
    // The whole volume over the free slots, in equal parts.
    for (const std::size_t k : free) add_particle(f, slots_[k], owed / static_cast<double>(free.size()));
  } else {
    const auto whole = static_cast<std::size_t>(std::floor(owed / v_ref_));
    congested = whole > free.size();
    for (std::size_t n = 0; n < std::min(whole, free.size()); ++n) add_particle(f, slots_[free[n]], v_ref_);
  }
  owed = r_.owed_by(t) - ledger_.volume_in;
  if ((settle || congested) && owed > kRoundOff * r_.total()) {
    // The rest: to the water in the disc, or as one particle where the disc is empty.
    grow_inside(f, owed);
    if (ledger_.grown_volume == grown_before && f.size() == before && !free.empty())
      add_particle(f, slots_[free.front()], owed);
  }
  return f.size() != before || ledger_.grown_volume != grown_before;
}

void Spill::save(StateRecord& r, const std::string& prefix) const {
  r.scalars[prefix + "volume_in"] = ledger_.volume_in;
  r.scalars[prefix + "pollutant_in"] = ledger_.pollutant_in;
  r.scalars[prefix + "grown_volume"] = ledger_.grown_volume;
  r.integers[prefix + "particles_in"] = {ledger_.particles_in};
}

void Spill::restore(const StateRecord& r, const std::string& prefix) {
  if (!r.scalars.contains(prefix + "volume_in"))
    throw InputError("checkpoint: the state of spill '" + r_.name + "' is missing (it was written without this spill)");
  ledger_.volume_in = r.scalar(prefix + "volume_in");
  ledger_.pollutant_in = r.scalar(prefix + "pollutant_in");
  ledger_.grown_volume = r.scalar(prefix + "grown_volume");
  ledger_.particles_in = r.integer(prefix + "particles_in");
}

}  // namespace sphflood::boundaries
