// The case registry, spacing levels, orders and the checks' bookkeeping.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "case_support.hpp"
#include "sphflood/kernels/cubic_spline.hpp"

namespace sphflood::verify {

double CaseRecord::metric(std::string_view name) const {
  for (const auto& [key, value] : metrics)
    if (key == name) return value;
  throw std::out_of_range("case " + case_name + " records no metric '" + std::string(name) + "'");
}

namespace {
std::vector<CaseProvider>& providers() {
  static std::vector<CaseProvider> list;
  return list;
}
bool& cases_built() {
  static bool built = false;
  return built;
}
}  // namespace

void add_case_provider(CaseProvider provider) {
  auto& list = providers();
  if (std::find(list.begin(), list.end(), provider) != list.end()) return;
  if (cases_built()) throw std::logic_error("verify::add_case_provider after verify::cases() was built");
  list.push_back(provider);
}

const std::vector<CaseInfo>& cases() {
  static const std::vector<CaseInfo> all = [] {
    cases_built() = true;
    std::vector<CaseInfo> v;
    detail::add_dam_break_cases(v);
    detail::add_still_water_cases(v);
    detail::add_thacker_cases(v);
    detail::add_transport_cases(v);
    detail::add_decay_cases(v);
    detail::add_open_boundary_cases(v);
    detail::add_wall_cases(v);
    detail::add_splitting_cases(v);
    for (const CaseProvider p : providers()) p(v);
    return v;
  }();
  return all;
}

const CaseInfo* find_case(std::string_view name) {
  for (const auto& c : cases())
    if (c.name == name) return &c;
  return nullptr;
}

std::vector<double> spacings_for(const CaseInfo& info, Level level) {
  const auto& s = info.spacings;
  switch (level) {
    case Level::kQuick:
      return {s.begin(), s.begin() + static_cast<std::ptrdiff_t>(std::min(info.quick_spacings, s.size()))};
    case Level::kDefault:
      return {s.begin(), s.begin() + static_cast<std::ptrdiff_t>(info.reference + 1)};
    case Level::kFull:
      return s;
  }
  return s;
}

double reference_spacing(const CaseInfo& info) { return info.spacings.at(info.reference); }

CaseRecord run_case(const CaseInfo& info, double spacing) { return info.run(spacing); }

std::vector<double> observed_orders(const std::vector<CaseRecord>& records) {
  std::vector<double> orders(records.size(), detail::kNaN);
  for (std::size_t k = 1; k < records.size(); ++k) {
    const CaseRecord &a = records[k - 1], &b = records[k];
    if (a.e1 > 0.0 && b.e1 > 0.0 && a.spacing_m != b.spacing_m)
      orders[k] = std::log(a.e1 / b.e1) / std::log(a.spacing_m / b.spacing_m);
  }
  return orders;
}

void check_convergence(const CaseInfo& info, std::vector<CaseRecord>& records) {
  if (!info.expect_decreasing) return;
  for (std::size_t k = 1; k < records.size(); ++k) {
    CaseRecord& r = records[k];
    const CaseRecord& prev = records[k - 1];
    r.tolerance += "; E1 below the coarser spacing's";
    if (!(r.e1 < prev.e1)) {
      r.failures.push_back("E1 " + detail::num(r.e1) + " at " + detail::num(r.spacing_m) + " m, not below " +
                           detail::num(prev.e1) + " at " + detail::num(prev.spacing_m) + " m");
      r.passed = false;
    }
  }
}

namespace detail {

Setup cylindrical_dam_break(double half, double radius, double dx) {
  const double s = kernels::lattice_sum<2>(1.2);
  Setup out;
  for (double x = -half + 0.5 * dx; x < half; x += dx)
    for (double y = -half + 0.5 * dx; y < half; y += dx) {
      const double d = std::hypot(x, y) < radius ? 10.0 : 1.0;
      out.particles.add(x, y, kWaterDensity * d * dx * dx / s, kWaterDensity * d, 1.2 * dx);
    }
  out.config.walls.x_min = out.config.walls.y_min = -half;
  out.config.walls.x_max = out.config.walls.y_max = half;
  out.config.calibrate_masses = false;
  return out;
}

std::string num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", value);
  return buffer;
}

CaseRecord make_record(const std::string& name, int dimension, const std::string& field, double spacing) {
  CaseRecord r;
  r.case_name = name;
  r.dimension = dimension;
  r.field = field;
  r.spacing_m = spacing;
  r.e1 = r.e2 = r.einf = r.mass_error = r.min_c = r.max_c = kNaN;
  return r;
}

void Checks::add(const std::string& target, bool ok, const std::string& measured) {
  targets_.push_back(target);
  if (!ok) record_.failures.push_back(target + " (measured " + measured + ")");
}

void Checks::at_most(const std::string& what, double value, double bound) {
  add(what + " <= " + num(bound), value <= bound, num(value));
}
void Checks::below(const std::string& what, double value, double bound) {
  add(what + " < " + num(bound), value < bound, num(value));
}
void Checks::at_least(const std::string& what, double value, double bound) {
  add(what + " >= " + num(bound), value >= bound, num(value));
}
void Checks::above(const std::string& what, double value, double bound) {
  add(what + " > " + num(bound), value > bound, num(value));
}
void Checks::near(const std::string& what, double value, double target, double tolerance) {
  add(what + " within " + num(tolerance) + " of " + num(target), std::abs(value - target) <= tolerance,
      num(value));
}
void Checks::equal(const std::string& what, double value, double target) {
  add(what + " == " + num(target), value == target, num(value));
}
void Checks::holds(const std::string& what, bool condition) { add(what, condition, condition ? "yes" : "no"); }

void Checks::finish() {
  std::string text;
  for (const auto& t : targets_) text += (text.empty() ? "" : "; ") + t;
  record_.tolerance = text;
  record_.passed = record_.failures.empty();
}

}  // namespace detail
}  // namespace sphflood::verify
