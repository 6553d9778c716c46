// Open boundaries: time series (hydrographs), boundary geometry, and buffer states by Riemann invariants [formulation §4.2].
#include "sphflood/boundaries/open_boundary.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "sphflood/core/error.hpp"

namespace sphflood::boundaries {

// ---------------------------------------------------------------------------------------------
// TimeSeries

TimeSeries TimeSeries::constant(double value) {
  if (!std::isfinite(value)) throw InputError("a constant boundary value must be finite");
  TimeSeries s;
  s.value_ = value;
  return s;
}

TimeSeries TimeSeries::table(std::vector<double> times, std::vector<double> values, std::string name) {
  if (times.size() != values.size())
    throw InputError(name + ": " + std::to_string(times.size()) + " times but " +
                     std::to_string(values.size()) + " values");
  if (times.size() < 2)
    throw InputError(name + ": a time series needs at least two rows (got " + std::to_string(times.size()) +
                     "); give a constant instead");
  for (std::size_t k = 0; k < times.size(); ++k) {
    std::ostringstream m;
    if (!std::isfinite(times[k]) || !std::isfinite(values[k]))
      m << name << ": row " << k + 1 << " is not finite (" << times[k] << ", " << values[k] << ")";
    else if (k > 0 && !(times[k] > times[k - 1]))
      m << name << ": times must increase strictly, but row " << k + 1 << " has t = " << times[k]
        << " s after t = " << times[k - 1] << " s";
    if (!m.str().empty()) throw InputError(m.str());
  }
  TimeSeries s;
  s.times_ = std::move(times);
  s.values_ = std::move(values);
  s.name_ = std::move(name);
  return s;
}

namespace {

std::string_view trim(std::string_view s) {
  const auto not_space = [](char c) { return c != ' ' && c != '\t' && c != '\r'; };
  while (!s.empty() && !not_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && !not_space(s.back())) s.remove_suffix(1);
  return s;
}

bool parse_number(std::string_view cell, double& out) {
  cell = trim(cell);
  if (cell.empty()) return false;
  if (cell.front() == '+') cell.remove_prefix(1);
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), out);
  return ec == std::errc() && end == cell.data() + cell.size();
}

}  // namespace

TimeSeries TimeSeries::parse_csv(std::string_view text, const std::string& source) {
  std::vector<double> times, values;
  bool header = false;
  std::size_t line_no = 0;
  while (!text.empty()) {
    const std::size_t nl = text.find('\n');
    std::string_view line = trim(text.substr(0, nl));
    text = nl == std::string_view::npos ? std::string_view() : text.substr(nl + 1);
    ++line_no;
    if (line.empty() || line.front() == '#') continue;
    if (!header) {  // the header names the columns; its words are not checked
      header = true;
      continue;
    }
    const std::size_t comma = line.find(',');
    double t = 0.0, v = 0.0;
    const bool two = comma != std::string_view::npos && line.find(',', comma + 1) == std::string_view::npos;
    if (!two || !parse_number(line.substr(0, comma), t) || !parse_number(line.substr(comma + 1), v)) {
      std::ostringstream m;
      m << source << " line " << line_no << ": expected two numbers \"time_s, value\", got \"" << line << "\"";
      throw InputError(m.str());
    }
    times.push_back(t);
    values.push_back(v);
  }
  if (!header) throw InputError(source + ": empty time series (a header row and at least two rows expected)");
  return table(std::move(times), std::move(values), source);
}

TimeSeries TimeSeries::read_csv(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read the time series " + path.string());
  std::ostringstream text;
  text << in.rdbuf();
  return parse_csv(text.str(), path.string());
}

double TimeSeries::start_time() const {
  return is_constant() ? -std::numeric_limits<double>::infinity() : times_.front();
}

double TimeSeries::end_time() const {
  return is_constant() ? std::numeric_limits<double>::infinity() : times_.back();
}

void TimeSeries::check_covers(double t0, double t1) const {
  if (is_constant() || (t0 >= times_.front() && t1 <= times_.back())) return;
  std::ostringstream m;
  m << name_ << ": the series covers [" << times_.front() << ", " << times_.back()
    << "] s but the run needs [" << t0 << ", " << t1 << "] s; extend the series";
  throw InputError(m.str());
}

double TimeSeries::at(double t) const {
  if (is_constant()) return value_;
  check_covers(t, t);
  // The segment [t_k, t_k+1] holding t (the last one for t = t_end).
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t k = std::min<std::size_t>(static_cast<std::size_t>(it - times_.begin()), times_.size() - 1) - 1;
  const double w = (t - times_[k]) / (times_[k + 1] - times_[k]);
  return values_[k] + w * (values_[k + 1] - values_[k]);
}

double TimeSeries::integral(double t0, double t1) const {
  if (t1 < t0) throw InputError(name_ + ": integral over a reversed interval");
  if (is_constant()) return value_ * (t1 - t0);
  check_covers(t0, t1);
  // Trapezoids over the rows inside (t0, t1), exact for the piecewise-linear series.
  double sum = 0.0, ta = t0, va = at(t0);
  for (std::size_t k = 0; k < times_.size(); ++k) {
    if (times_[k] <= t0) continue;
    if (times_[k] >= t1) break;
    sum += 0.5 * (va + values_[k]) * (times_[k] - ta);
    ta = times_[k];
    va = values_[k];
  }
  return sum + 0.5 * (va + at(t1)) * (t1 - ta);
}

double TimeSeries::minimum(double t0, double t1) const {
  if (is_constant()) return value_;
  check_covers(t0, t1);
  // A piecewise-linear function takes its minimum at an end or at a row.
  double m = std::min(at(t0), at(t1));
  for (std::size_t k = 0; k < times_.size(); ++k)
    if (times_[k] > t0 && times_[k] < t1) m = std::min(m, values_[k]);
  return m;
}

// ---------------------------------------------------------------------------------------------
// Names

OpenBoundaryKind open_boundary_kind_from_name(const std::string& name) {
  if (name == "inflow") return OpenBoundaryKind::kInflow;
  if (name == "outflow") return OpenBoundaryKind::kOutflow;
  throw InputError("open boundary kind must be \"inflow\" or \"outflow\" (got \"" + name + "\")");
}

std::string to_string(OpenBoundaryKind kind) {
  return kind == OpenBoundaryKind::kInflow ? "inflow" : "outflow";
}

std::string to_string(FlowRegime regime) {
  return regime == FlowRegime::kSubcritical ? "subcritical" : "supercritical";
}

// ---------------------------------------------------------------------------------------------
// Buffer state

namespace {

// Subcritical discharge inflow: c = sqrt(g d) with q g / c^2 - 2 c = R (R = u_n,I - 2 c_I, the
// outgoing invariant). The left side falls strictly from +inf to -inf for q > 0, so the root is
// unique; Newton from above (where the function is convex) converges monotonically.
double celerity_for_discharge(double q, double R) {
  const double g = kGravity;
  // Start above the root: c with -2c = R + 1 (and at least where q g / c^2 is small).
  double c = std::max({1e-3, -0.5 * R + 1.0, std::cbrt(q * g)});
  while (q * g / (c * c) - 2.0 * c - R > 0.0) c *= 2.0;
  for (int it = 0; it < 100; ++it) {
    const double f = q * g / (c * c) - 2.0 * c - R;
    const double df = -2.0 * q * g / (c * c * c) - 2.0;
    const double next = c - f / df;
    if (!(next > 0.0)) {
      c *= 0.5;
      continue;
    }
    if (std::abs(next - c) <= 1e-15 * c) return next;
    c = next;
  }
  return c;
}

}  // namespace

BufferState buffer_state(const ImposedState& bc, const InteriorState& in, SubcriticalInvariant invariant,
                         double min_depth) {
  const double g = kGravity, sqrt_g = std::sqrt(kGravity);
  const bool has_d = bc.depth == bc.depth, has_u = bc.velocity == bc.velocity;
  const bool has_q = bc.unit_discharge == bc.unit_discharge;
  const bool imposes_flow = has_u || has_q;
  // The Froude number of the flow the boundary carries: the imposed one where a velocity or a
  // discharge is given (a supercritical inflow into a still pool is supercritical), the
  // interior's otherwise (a depth-imposed outflow's velocity comes from the interior).
  const double d_ref = std::max(imposes_flow && has_d ? bc.depth : in.depth, min_depth);
  const double u_ref = has_u ? bc.velocity : has_q ? bc.unit_discharge / d_ref : in.u_n;
  BufferState s;
  s.froude = u_ref / std::sqrt(g * d_ref);
  s.u_t = imposes_flow ? 0.0 : in.u_t;
  if (s.froude >= 1.0) {
    // Supercritical inflow: both characteristics come from outside.
    s.regime = FlowRegime::kSupercritical;
    s.depth = d_ref;
    s.u_n = has_u ? bc.velocity : has_q ? bc.unit_discharge / d_ref : in.u_n;
    return s;
  }
  if (s.froude <= -1.0) {
    // Supercritical outflow: nothing travels in from the boundary.
    s.regime = FlowRegime::kSupercritical;
    s.depth = std::max(in.depth, min_depth);
    s.u_n = in.u_n;
    s.u_t = in.u_t;
    return s;
  }
  s.regime = FlowRegime::kSubcritical;
  const double sqrt_di = std::sqrt(std::max(in.depth, 0.0));
  if (has_u) {
    // u_n - 2 sqrt(g d) conserved: sqrt(d) = sqrt(d_I) + (u_bc - u_I) / (2 sqrt g). The original
    // code has (u_I - u_bc), which lowers the depth where water is pushed in.
    const double jump = invariant == SubcriticalInvariant::kCharacteristic ? bc.velocity - in.u_n
                                                                           : in.u_n - bc.velocity;
    const double root = std::max(sqrt_di + jump / (2.0 * sqrt_g), std::sqrt(min_depth));
    s.depth = root * root;
    s.u_n = bc.velocity;
  } else if (has_q) {
    if (bc.unit_discharge <= 0.0) {
      // No inflow: a still wall-like state (depth from the invariant with u = 0).
      const double root = std::max(sqrt_di - in.u_n / (2.0 * sqrt_g), std::sqrt(min_depth));
      s.depth = root * root;
      s.u_n = 0.0;
    } else {
      const double c = celerity_for_discharge(bc.unit_discharge, in.u_n - 2.0 * sqrt_g * sqrt_di);
      s.depth = std::max(c * c / g, min_depth);
      s.u_n = bc.unit_discharge / s.depth;
    }
  } else if (has_d) {
    s.depth = std::max(bc.depth, min_depth);
    s.u_n = in.u_n - 2.0 * sqrt_g * (sqrt_di - std::sqrt(bc.depth));
  } else {
    s.depth = std::max(in.depth, min_depth);
    s.u_n = in.u_n;
  }
  return s;
}

// ---------------------------------------------------------------------------------------------
// Geometry and data

OpenBoundary OpenBoundary::point_1d(double x_b, int inward_sign) {
  OpenBoundary b;
  // n = t turned +90 degrees: t = (0, -1) gives n = (+1, 0).
  const double s = inward_sign >= 0 ? 1.0 : -1.0;
  b.start = Vec2(x_b, 0.5 * s);
  b.end = Vec2(x_b, -0.5 * s);
  return b;
}

Vec2 OpenBoundary::local(const Vec2& x) const {
  const Vec2 r = x - start;
  return Vec2(r.dot(normal()), r.dot(tangent()));
}

bool OpenBoundary::in_buffer(const Vec2& x, double width, int dim) const {
  const Vec2 p = local(x);
  if (!(p.x() < 0.0 && p.x() >= -width)) return false;
  return dim == 1 || (p.y() >= 0.0 && p.y() <= length());
}

ImposedState OpenBoundary::imposed(double t) const {
  ImposedState s;
  if (depth) s.depth = depth->at(t);
  if (velocity) s.velocity = velocity->at(t);
  if (discharge)
    s.unit_discharge = discharge_unit == DischargeUnit::kTotal ? discharge->at(t) / length() : discharge->at(t);
  return s;
}

double OpenBoundary::imposed_volume(double t0, double t1) const {
  if (!discharge) return 0.0;
  const double v = discharge->integral(t0, t1);
  return discharge_unit == DischargeUnit::kTotal ? v : v * length();
}

void OpenBoundary::validate(double t0, double t1) const {
  const std::string who = "open boundary \"" + name + "\" (" + to_string(kind) + ")";
  const auto fail = [&](const std::string& what) { throw InputError(who + ": " + what); };
  if (!(length() > 0.0) || !std::isfinite(length())) fail("the line has no length (start == end)");
  if (layers < 1) fail("needs at least one buffer layer");
  if (discharge && velocity) fail("give either a velocity or a discharge, not both");
  if (discharge && kind == OpenBoundaryKind::kOutflow)
    fail("a discharge can only be imposed on an inflow (an outflow takes a depth, a velocity or nothing)");
  if (kind == OpenBoundaryKind::kInflow && !discharge && !velocity)
    fail("an inflow needs a velocity or a discharge");
  const auto covers = [&](const std::optional<TimeSeries>& s, const char* what) {
    if (!s) return;
    try {
      s->check_covers(t0, t1);
    } catch (const InputError& e) {
      fail(std::string(what) + ": " + e.what());
    }
  };
  covers(depth, "depth");
  covers(velocity, "velocity");
  covers(discharge, "discharge");
  if (kind == OpenBoundaryKind::kInflow) {
    try {
      concentration.check_covers(t0, t1);
    } catch (const InputError& e) {
      fail(std::string("concentration: ") + e.what());
    }
  }
  const auto non_negative = [&](const TimeSeries& s, const char* what) {
    if (s.minimum(t0, t1) < 0.0) fail(std::string(what) + " must not be negative");
  };
  if (depth) non_negative(*depth, "depth");
  if (kind == OpenBoundaryKind::kInflow) non_negative(concentration, "concentration");
}

}  // namespace sphflood::boundaries
