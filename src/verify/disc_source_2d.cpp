// Disc-in-uniform-flow solution: exact chord integrals, Gauss-Legendre across the disc, channel walls by images or cosines.
#include "sphflood/verify/disc_source_2d.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sphflood/verify/special_functions.hpp"

namespace sphflood::verify {

namespace {

// Beyond this many widths sqrt(4 D t) a Gaussian is below exp(-49) ~ 5e-22 of its peak, so
// chords and images farther away change C by less than that (relative to c0).
constexpr double kReach = 7.0;
// The cosine series is cut where exp(-n^2 pi^2 D t / W^2) < 1e-18: n^2 pi^2 D t / W^2 > 41.4.
constexpr double kCosineCut = 41.4;
// Gauss-Legendre order of one panel when the integrand has to be split (its features are
// about one panel wide then, which 32 nodes integrate to machine precision).
constexpr int kPanelOrder = 32;
constexpr int kMaxPanels = 4096;

// Rules are cached per thread: the same few orders are used for millions of evaluations, and a
// thread-local cache needs no lock when a caller evaluates a field in parallel.
const GaussLegendreRule& rule_of_order(int n) {
  thread_local std::map<int, GaussLegendreRule> cache;
  auto found = cache.find(n);
  if (found == cache.end()) found = cache.emplace(n, gauss_legendre(n)).first;
  return found->second;
}

int images_needed(double spread, double width) {
  // For y, y_s in [0, W] the k-th image is at least 2 W |k| - W away.
  return static_cast<int>(std::ceil((kReach * spread + width) / (2.0 * width)));
}

int modes_needed(double diffusivity_time, double width) {
  const double decay = kPi * kPi * diffusivity_time / (width * width);
  return static_cast<int>(std::ceil(std::sqrt(kCosineCut / decay)));
}

ChannelSeries resolve_series(ChannelSeries series, int images, int modes) {
  if (series != ChannelSeries::kAuto) return series;
  // Each image index k costs two exponentials; each mode one exponential and two cosines.
  return modes <= 2 * images + 1 ? ChannelSeries::kCosine : ChannelSeries::kImages;
}

// The interval [low, high] of source offsets y' - y_c inside the disc that can matter.
struct Range {
  double low;
  double high;
  bool empty() const { return !(low < high); }
};

// The channel kernel of channel_kernel() for one receiving point y and many source positions:
// everything that does not depend on the source (series choice, decay factors, cos(n pi y / W))
// is computed once, which the quadrature over the disc calls ~100 times per point.
class ChannelSum {
 public:
  ChannelSum(double y, double width, double diffusivity, double t, ChannelSeries series)
      : y_(y), width_(width), four_dt_(4.0 * diffusivity * t) {
    if (!(width > 0.0) || !(diffusivity * t > 0.0)) {
      throw std::invalid_argument("channel kernel needs width > 0 and diffusivity * t > 0 (got W = " +
                                  std::to_string(width) + ", D t = " +
                                  std::to_string(diffusivity * t) + ")");
    }
    const double spread = std::sqrt(four_dt_);
    images_ = images_needed(spread, width);
    const int modes = modes_needed(diffusivity * t, width);
    use_images_ = resolve_series(series, images_, modes) == ChannelSeries::kImages;
    if (use_images_) {
      norm_ = 1.0 / (std::sqrt(kPi) * spread);
      return;
    }
    norm_ = 1.0 / width;
    const double decay = kPi * kPi * diffusivity * t / (width * width);
    amplitudes_.resize(static_cast<std::size_t>(modes));
    for (int n = 1; n <= modes; ++n) {
      amplitudes_[static_cast<std::size_t>(n - 1)] =
          2.0 * std::exp(-static_cast<double>(n) * n * decay) * std::cos(n * kPi * y / width);
    }
  }

  double at(double y_source) const {
    if (use_images_) {
      double sum = 0.0;
      for (int k = -images_; k <= images_; ++k) {
        const double direct = y_ - y_source - 2.0 * width_ * k;
        const double mirrored = y_ + y_source - 2.0 * width_ * k;
        sum += std::exp(-direct * direct / four_dt_) + std::exp(-mirrored * mirrored / four_dt_);
      }
      return norm_ * sum;
    }
    // cos(n theta) by the Chebyshev recurrence cos((n+1) theta) = 2 cos(theta) cos(n theta) -
    // cos((n-1) theta): one cosine per source instead of one per mode.
    const double first = std::cos(kPi * y_source / width_);
    double previous = 1.0, current = first, sum = 1.0;
    for (const double amplitude : amplitudes_) {
      sum += amplitude * current;
      const double next = 2.0 * first * current - previous;
      previous = current;
      current = next;
    }
    return norm_ * sum;
  }

 private:
  double y_, width_, four_dt_;
  double norm_ = 0.0;
  int images_ = 0;
  bool use_images_ = true;
  std::vector<double> amplitudes_;  // 2 exp(-n^2 pi^2 D t / W^2) cos(n pi y / W), n = 1..N
};

}  // namespace

double channel_kernel(double y, double y_source, double width, double diffusivity, double t,
                      ChannelSeries series) {
  return ChannelSum(y, width, diffusivity, t, series).at(y_source);
}

double DiscSource2D::concentration(double x, double y, double t) const {
  const bool channel = domain == DiscDomain::kChannel;
  if (!(radius > 0.0)) throw std::invalid_argument("DiscSource2D: radius must be > 0");
  if (d_long < 0.0 || d_trans < 0.0) {
    throw std::invalid_argument("DiscSource2D: diffusivities must be >= 0");
  }
  if (d_long == 0.0 && d_trans > 0.0) {
    // Longitudinal dispersion is never smaller than transverse mixing in a real flow, and this
    // limit would need the integral the other way round.
    throw std::invalid_argument("DiscSource2D: d_long = 0 with d_trans > 0 is not supported");
  }
  if (channel) {
    if (velocity.y() != 0.0) {
      throw std::invalid_argument("DiscSource2D: in a channel the velocity must be along x");
    }
    if (centre.y() - radius < 0.0 || centre.y() + radius > channel_width) {
      throw std::invalid_argument("DiscSource2D: the disc must lie inside the channel 0 <= y <= " +
                                  std::to_string(channel_width));
    }
  }

  // The channel solution is even about each wall, so a point just outside (an SPH particle
  // that overshot a wall) sees the mirror value; this also keeps the image count below valid.
  if (channel) {
    if (y < 0.0) y = -y;
    if (y > channel_width) y = 2.0 * channel_width - y;
  }
  // Offsets from the advected centre, along the flow (xi) and across it (eta). The channel's
  // walls fix the axes to x and y.
  const Vec2 offset = Vec2(x, y) - centre_at(std::max(t, 0.0));
  double xi = offset.x();
  double eta = offset.y();
  const double speed = velocity.norm();
  if (!channel && speed > 0.0) {
    const Vec2 along = velocity / speed;
    xi = offset.dot(along);
    eta = along.x() * offset.y() - along.y() * offset.x();
  }

  if (t <= 0.0 || (d_long == 0.0 && d_trans == 0.0)) {
    return xi * xi + eta * eta <= radius * radius ? c0 : 0.0;
  }

  const double spread_long = std::sqrt(4.0 * d_long * t);
  // Inner integral along the flow over the chord of half-width w, exact.
  const auto chord = [&](double w) {
    return 0.5 * erf_difference((xi + w) / spread_long, (xi - w) / spread_long);
  };
  if (d_trans == 0.0) {
    // No transverse spreading: only the chord through the point itself contributes (images of a
    // disc inside the channel lie outside it, so walls change nothing).
    if (std::abs(eta) >= radius) return 0.0;
    return c0 * chord(std::sqrt(radius * radius - eta * eta));
  }

  const double spread_trans = std::sqrt(4.0 * d_trans * t);
  Range range{-radius, radius};
  // Chords farther than kReach spreads along the flow contribute nothing.
  const double excess = std::abs(xi) - kReach * spread_long;
  if (excess >= radius) return 0.0;
  if (excess > 0.0) {
    const double half = std::sqrt(radius * radius - excess * excess);
    range.low = std::max(range.low, -half);
    range.high = std::min(range.high, half);
  }
  // Likewise across the flow; in the channel, around every image of the point.
  if (channel) {
    const double width = channel_width;
    const int images = images_needed(spread_trans, width) + 1;
    Range hull{radius, -radius};
    for (int k = -images; k <= images; ++k) {
      for (const double image : {y + 2.0 * width * k, -y + 2.0 * width * k}) {
        const double low = std::max(range.low, image - centre.y() - kReach * spread_trans);
        const double high = std::min(range.high, image - centre.y() + kReach * spread_trans);
        if (low < high) {
          hull.low = std::min(hull.low, low);
          hull.high = std::max(hull.high, high);
        }
      }
    }
    range = hull;
  } else {
    range.low = std::max(range.low, eta - kReach * spread_trans);
    range.high = std::min(range.high, eta + kReach * spread_trans);
  }
  if (range.empty()) return 0.0;

  // y' - y_c = R sin(phi): dy' = R cos(phi) dphi = w dphi removes the square-root endpoint
  // behaviour of the chord length, leaving a smooth integrand. Its features are about
  // min(spread)/R wide in phi, which sets the number of panels.
  const double phi_low = std::asin(std::clamp(range.low / radius, -1.0, 1.0));
  const double phi_high = std::asin(std::clamp(range.high / radius, -1.0, 1.0));
  const double feature = std::min(spread_long, spread_trans) / radius;
  const int panels = static_cast<int>(
      std::clamp(std::ceil((phi_high - phi_low) / (2.0 * feature)), 1.0, double{kMaxPanels}));
  const GaussLegendreRule& rule = rule_of_order(panels == 1 ? quadrature_order : kPanelOrder);
  const double panel_half = 0.5 * (phi_high - phi_low) / panels;
  const double free_norm = 1.0 / (std::sqrt(kPi) * spread_trans);
  std::optional<ChannelSum> channel_sum;
  if (channel) channel_sum.emplace(y, channel_width, d_trans, t, series);

  double sum = 0.0;
  for (int p = 0; p < panels; ++p) {
    const double mid = phi_low + (2 * p + 1) * panel_half;
    for (std::size_t k = 0; k < rule.nodes.size(); ++k) {
      const double phi = mid + panel_half * rule.nodes[k];
      const double source = radius * std::sin(phi);  // y' - y_c
      const double w = radius * std::cos(phi);
      double across;
      if (channel) {
        across = channel_sum->at(centre.y() + source);
      } else {
        const double gap = eta - source;
        across = free_norm * std::exp(-gap * gap / (spread_trans * spread_trans));
      }
      sum += rule.weights[k] * w * chord(w) * across;
    }
  }
  return c0 * panel_half * sum;
}

}  // namespace sphflood::verify
