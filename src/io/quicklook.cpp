// Quick-look PNG rendering: hillshade, ramp colours, bitmap-font labels, GDAL MEM -> PNG, atomic.
#include "sphflood/io/quicklook.hpp"

#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "bitmap_font.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/core/types.hpp"
#include "sphflood/io/gdal_session.hpp"

namespace sphflood::io {
namespace fs = std::filesystem;

namespace {

using Rgb = std::array<std::uint8_t, 3>;

constexpr Rgb kWhite{255, 255, 255};
constexpr Rgb kBlack{0, 0, 0};
constexpr Rgb kInk{32, 32, 32};    // text
constexpr Rgb kFrame{96, 96, 96};  // map and colour-bar outlines

// Layout constants, px.
constexpr int kMargin = 16;
constexpr int kTitleScale = 3;
constexpr int kLabelScale = 2;
constexpr int kGap = 12;        // between title and map, map and scale bar
constexpr int kLegendGap = 28;  // between map and legend
constexpr int kBarWidth = 24;
constexpr int kTickLength = 6;
constexpr int kScaleBarHeight = 8;

struct Stop {
  double t;
  Rgb colour;
};

// The stops of raster_writer.cpp's write_qml, as numbers: a legend that matches the QGIS style of
// the same raster. tests/unit/io/quicklook_test.cpp parses write_qml's output and checks that
// these stay equal to it.
const std::vector<Stop>& stops(ColourRamp ramp) {
  static const std::vector<Stop> concentration{{0.0, {0xff, 0xff, 0xcc}}, {0.25, {0xfe, 0xd9, 0x76}},
                                               {0.5, {0xfd, 0x8d, 0x3c}}, {0.75, {0xe3, 0x1a, 0x1c}},
                                               {1.0, {0x80, 0x00, 0x26}}};
  static const std::vector<Stop> depth{{0.0, {0xf7, 0xfb, 0xff}}, {0.25, {0xc6, 0xdb, 0xef}},
                                       {0.5, {0x6b, 0xae, 0xd6}}, {0.75, {0x21, 0x71, 0xb5}},
                                       {1.0, {0x08, 0x30, 0x6b}}};
  static const std::vector<Stop> elevation{{0.0, {0x1a, 0x96, 0x41}}, {0.33, {0xa6, 0xd9, 0x6a}},
                                           {0.66, {0xfd, 0xae, 0x61}}, {1.0, {0xf5, 0xf5, 0xf5}}};
  static const std::vector<Stop> slope{{0.0, {0xff, 0xff, 0xff}}, {0.5, {0xfc, 0x8d, 0x59}},
                                       {1.0, {0x7f, 0x00, 0x00}}};
  static const std::vector<Stop> time{{0.0, {0x44, 0x01, 0x54}}, {0.25, {0x3b, 0x52, 0x8b}},
                                      {0.5, {0x21, 0x91, 0x8c}}, {0.75, {0x5e, 0xc9, 0x62}},
                                      {1.0, {0xfd, 0xe7, 0x25}}};
  static const std::vector<Stop> hazard{{0.0, {0x1a, 0x98, 0x50}}, {0.2, {0x91, 0xcf, 0x60}},
                                        {0.4, {0xfe, 0xe0, 0x8b}}, {0.6, {0xfc, 0x8d, 0x59}},
                                        {0.8, {0xd7, 0x30, 0x27}}, {1.0, {0x67, 0x00, 0x1f}}};
  switch (ramp) {
    case ColourRamp::kConcentration: return concentration;
    case ColourRamp::kDepth: return depth;
    case ColourRamp::kElevation: return elevation;
    case ColourRamp::kSlope: return slope;
    case ColourRamp::kTime: return time;
    case ColourRamp::kHazard: return hazard;
  }
  return concentration;
}

// Metres per map unit along x and y: 1 for projected CRSs; for a geographic DEM (degrees) the
// local spherical values at the DEM's central latitude, good to a few per mille for a scale bar.
std::pair<double, double> metres_per_unit(const terrain::GeoReference& geo) {
  if (!geo.geographic) return {1.0, 1.0};
  const auto e = geo.extent();
  const double lat = 0.5 * (e[1] + e[3]) * kPi / 180.0;
  return {111320.0 * std::cos(lat), 110574.0};
}

// Largest 1, 2 or 5 x 10^k not above `value` (> 0).
double round_down_125(double value) {
  const double p = std::pow(10.0, std::floor(std::log10(value)));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * p <= value * (1.0 + 1e-12)) return m * p;
  return p;
}

// Tick label with as many significant digits as the step needs and no more (so 0.30000000000000004
// prints as 0.3 and 1000.0012 keeps its decimals).
std::string tick_label(double value, double step) {
  if (std::abs(value) < step * 1e-9) value = 0.0;
  const double magnitude = std::max(std::abs(value), step);
  const int digits = std::clamp(static_cast<int>(std::ceil(std::log10(magnitude / step) + 1e-9)) + 2, 1, 15);
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*g", digits, value);
  return buffer;
}

std::string scale_label(double metres) {
  char buffer[64];
  if (metres >= 1000.0)
    std::snprintf(buffer, sizeof buffer, "%g km", metres / 1000.0);
  else if (metres >= 1.0)
    std::snprintf(buffer, sizeof buffer, "%g m", metres);
  else
    std::snprintf(buffer, sizeof buffer, "%g cm", metres * 100.0);
  return buffer;
}

std::string legend_title(const QuicklookSpec& spec) {
  std::string t = spec.field_name.empty() ? std::string("value") : spec.field_name;
  if (!spec.unit.empty()) t += " (" + spec.unit + ")";
  return t;
}

void check_spec(const QuicklookSpec& spec) {
  const auto bad = [](const std::string& why) {
    throw Error(ExitCode::kNumerical, "internal: quick-look image: " + why);
  };
  if (!spec.dem) bad("no DEM given");
  const terrain::Dem& dem = *spec.dem;
  if (dem.width() <= 0 || dem.height() <= 0 || dem.elevation.size() != dem.cell_count() ||
      dem.valid.size() != dem.elevation.size() ||
      dem.cell_count() != static_cast<std::size_t>(dem.width()) * dem.height())
    bad("the DEM arrays do not match its " + std::to_string(dem.width()) + " x " +
        std::to_string(dem.height()) + " grid");
  if (dem.geo.rotated()) bad("rotated DEM grids are not supported");
  if (spec.field) {
    const RasterGrid& f = *spec.field;
    if (f.values.size() != static_cast<std::size_t>(f.geo.width) * f.geo.height)
      bad("the field has " + std::to_string(f.values.size()) + " values for a " +
          std::to_string(f.geo.width) + " x " + std::to_string(f.geo.height) + " grid");
    if (f.geo.rotated()) bad("rotated field grids are not supported");
  }
  if (spec.min_map_width < 1 || spec.max_map_size < spec.min_map_width)
    bad("min_map_width must be >= 1 and <= max_map_size");
  if (!(spec.opacity >= 0.0 && spec.opacity <= 1.0)) bad("opacity must be in [0, 1]");
}

// ---- drawing ----

class Canvas {
 public:
  Canvas(int width, int height) : width_(width), height_(height), rgb_(3ull * width * height, 255) {}

  void set(int x, int y, const Rgb& c) {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
    std::uint8_t* p = &rgb_[3 * (static_cast<std::size_t>(y) * width_ + x)];
    p[0] = c[0];
    p[1] = c[1];
    p[2] = c[2];
  }
  void fill(int x, int y, int w, int h, const Rgb& c) {
    for (int j = y; j < y + h; ++j)
      for (int i = x; i < x + w; ++i) set(i, j, c);
  }
  void outline(int x, int y, int w, int h, const Rgb& c) {
    fill(x, y, w, 1, c);
    fill(x, y + h - 1, w, 1, c);
    fill(x, y, 1, h, c);
    fill(x + w - 1, y, 1, h, c);
  }
  // Text with its top-left corner at (x, y).
  void text(std::string_view s, int x, int y, int scale, const Rgb& c) {
    for (std::size_t k = 0; k < s.size(); ++k) {
      const int x0 = x + static_cast<int>(k) * detail::kGlyphAdvance * scale;
      for (int row = 0; row < detail::kGlyphHeight; ++row)
        for (int col = 0; col < detail::kGlyphWidth; ++col)
          if (detail::glyph_pixel(s[k], col, row)) fill(x0 + col * scale, y + row * scale, scale, scale, c);
    }
  }
  int width() const { return width_; }
  int height() const { return height_; }
  std::uint8_t* data() { return rgb_.data(); }

 private:
  int width_, height_;
  std::vector<std::uint8_t> rgb_;  // pixel-interleaved RGB, row 0 at the top
};

Rgb blend(const Rgb& over, const Rgb& under, double alpha) {
  Rgb out{};
  for (int k = 0; k < 3; ++k)
    out[k] = static_cast<std::uint8_t>(std::lround(alpha * over[k] + (1.0 - alpha) * under[k]));
  return out;
}

// Lightened hillshade grey: 64 in full shadow, 255 facing the sun, so that the pale end of a ramp
// still stands out and shadowed slopes stay readable under colour.
std::uint8_t shade_grey(double shade) { return static_cast<std::uint8_t>(std::lround(64.0 + 191.0 * shade)); }

// Continuous DEM cell position (col, row) of the centre of map pixel i (or j) along one axis.
double cell_position(int pixel, const QuicklookLayout& layout, int cells) {
  if (layout.upsample > 1) return (pixel + 0.5) / layout.upsample;
  const int cell = std::min(cells - 1, pixel * layout.downsample + layout.downsample / 2);
  return cell + 0.5;
}

void fail_write(const fs::path& png, const fs::path& temporary, const std::string& what,
                const detail::GdalErrorCapture& capture) {
  std::error_code ec;
  fs::remove(temporary, ec);
  const std::string detail = capture.last_message();
  throw Error(ExitCode::kBadInput, "cannot write quick-look image " + png.string() + ": " + what +
                                       (detail.empty() ? std::string{} : " (" + detail + ")"));
}

}  // namespace

std::array<std::uint8_t, 3> ramp_colour(ColourRamp ramp, double t) {
  const std::vector<Stop>& s = stops(ramp);
  if (!(t > s.front().t)) return s.front().colour;  // also NaN
  if (t >= s.back().t) return s.back().colour;
  std::size_t k = 1;
  while (s[k].t < t) ++k;
  const double w = (t - s[k - 1].t) / (s[k].t - s[k - 1].t);
  return blend(s[k].colour, s[k - 1].colour, w);
}

std::vector<double> legend_ticks(double min, double max) {
  if (!(max > min) || !std::isfinite(min) || !std::isfinite(max)) return {min};
  const double range = max - min;
  // Steps 5, 2.5, 2, 1 x 10^k from coarse to fine: the first one giving 3-5 ticks inside the
  // range wins (coarse steps give short, round labels).
  const double top = std::pow(10.0, std::ceil(std::log10(range)));
  for (double p = top; p >= top * 1e-3; p /= 10.0)
    for (const double m : {5.0, 2.5, 2.0, 1.0}) {
      const double step = m * p;
      const double first = std::ceil(min / step - 1e-9), last = std::floor(max / step + 1e-9);
      const double count = last - first + 1.0;
      if (count < 3.0 || count > 5.0) continue;
      std::vector<double> ticks;
      for (double k = first; k <= last; k += 1.0) ticks.push_back(std::clamp(k * step, min, max));
      return ticks;
    }
  return {min, 0.5 * (min + max), max};
}

std::vector<double> hillshade(const terrain::Dem& dem, double azimuth_deg, double altitude_deg) {
  const int w = dem.width(), h = dem.height();
  const auto [mx, my] = metres_per_unit(dem.geo);
  const double ew = std::abs(dem.geo.geotransform[1]) * mx;
  const double ns = std::abs(dem.geo.geotransform[5]) * my;
  // Whether +1 column points east and +1 row north: rows run south in north-up rasters (gt[5] < 0).
  const double east_sign = dem.geo.geotransform[1] >= 0.0 ? 1.0 : -1.0;
  const double north_sign = dem.geo.geotransform[5] > 0.0 ? 1.0 : -1.0;
  const double az = azimuth_deg * kPi / 180.0, alt = altitude_deg * kPi / 180.0;
  // Direction towards the sun in (east, north, up).
  const double lx = std::sin(az) * std::cos(alt), ly = std::cos(az) * std::cos(alt), lz = std::sin(alt);
  std::vector<double> shade(dem.cell_count(), std::numeric_limits<double>::quiet_NaN());
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      const std::size_t k = dem.index(c, r);
      if (!dem.valid[k]) continue;
      const double centre = dem.elevation[k];
      const auto z = [&](int dc, int dr) {
        const int cc = c + dc, rr = r + dr;
        if (cc < 0 || rr < 0 || cc >= w || rr >= h) return centre;
        const std::size_t kk = dem.index(cc, rr);
        return dem.valid[kk] ? dem.elevation[kk] : centre;
      };
      const double a = z(-1, -1), b = z(0, -1), cc = z(1, -1);
      const double d = z(-1, 0), f = z(1, 0);
      const double g = z(-1, 1), hh = z(0, 1), i = z(1, 1);
      const double dz_dcol = ((cc + 2.0 * f + i) - (a + 2.0 * d + g)) / (8.0 * ew);
      const double dz_drow = ((g + 2.0 * hh + i) - (a + 2.0 * b + cc)) / (8.0 * ns);
      const double p = east_sign * dz_dcol;    // dz/d(east)
      const double q = north_sign * dz_drow;   // dz/d(north)
      // Unit normal (-p, -q, 1)/|.| against the sun direction.
      const double cosine = (-p * lx - q * ly + lz) / std::sqrt(1.0 + p * p + q * q);
      shade[k] = std::max(0.0, cosine);
    }
  return shade;
}

QuicklookLayout quicklook_layout(const QuicklookSpec& spec) {
  check_spec(spec);
  const terrain::Dem& dem = *spec.dem;
  QuicklookLayout L;
  const int w = dem.width(), h = dem.height();
  const int longest = std::max(w, h);
  if (w < spec.min_map_width) {
    const int wanted = (spec.min_map_width + w - 1) / w;
    L.upsample = std::max(1, std::min(wanted, spec.max_map_size / longest));
  } else {
    L.downsample = (longest + spec.max_map_size - 1) / spec.max_map_size;
  }
  const auto pixels = [&](int cells) {
    return L.upsample > 1 ? cells * L.upsample : (cells + L.downsample - 1) / L.downsample;
  };

  const std::string title = spec.title.empty() ? legend_title(spec) : spec.title;
  L.title = {kMargin, kMargin, detail::text_width(title, kTitleScale), detail::text_height(kTitleScale)};
  L.map = {kMargin, L.title.y + L.title.height + kGap, pixels(w), pixels(h)};

  int right = L.map.x + L.map.width;
  int bottom = L.map.y + L.map.height;
  if (spec.field) {
    auto [lo, hi] = value_range(*spec.field);
    if (spec.min) lo = *spec.min;
    if (spec.max) hi = *spec.max;
    if (!(hi > lo)) hi = lo + 1.0;  // constant field: as write_qml does
    L.range_min = lo;
    L.range_max = hi;
    L.ticks = legend_ticks(lo, hi);
    const double step = L.ticks.size() > 1 ? L.ticks[1] - L.ticks[0] : hi - lo;
    int label_width = 0;
    for (const double t : L.ticks) label_width = std::max(label_width, detail::text_width(tick_label(t, step), kLabelScale));
    const int title_width = detail::text_width(legend_title(spec), kLabelScale);
    const int label_h = detail::text_height(kLabelScale);
    const int bar_height = std::clamp(L.map.height * 2 / 3, 160, 400);
    L.legend.x = right + kLegendGap;
    L.legend.y = L.map.y;
    L.legend.width = std::max(title_width, kBarWidth + kTickLength + 6 + label_width);
    L.colour_bar = {L.legend.x, L.legend.y + label_h + kGap, kBarWidth, bar_height};
    L.legend.height = L.colour_bar.y + bar_height + label_h / 2 - L.legend.y;
    right = L.legend.x + L.legend.width;
    bottom = std::max(bottom, L.legend.y + L.legend.height);
  }

  // Scale bar: a round length near a fifth of the map width.
  const auto [mx, my] = metres_per_unit(dem.geo);
  const double cell_m = std::abs(dem.geo.geotransform[1]) * mx;
  const double metres_per_pixel = L.upsample > 1 ? cell_m / L.upsample : cell_m * L.downsample;
  if (metres_per_pixel > 0.0 && std::isfinite(metres_per_pixel)) {
    L.scale_bar_m = round_down_125(0.2 * L.map.width * metres_per_pixel);
    const int bar_px = std::max(1, static_cast<int>(std::lround(L.scale_bar_m / metres_per_pixel)));
    const int label_w = detail::text_width(scale_label(L.scale_bar_m), kLabelScale);
    L.scale_bar = {L.map.x, L.map.y + L.map.height + kGap, bar_px + 8 + label_w,
                   std::max(kScaleBarHeight, detail::text_height(kLabelScale))};
    bottom = std::max(bottom, L.scale_bar.y + L.scale_bar.height);
    right = std::max(right, L.scale_bar.x + L.scale_bar.width);
  }
  L.width = std::max(right, L.title.x + L.title.width) + kMargin;
  L.height = bottom + kMargin;
  return L;
}

void write_quicklook_png(const fs::path& png, const QuicklookSpec& spec) {
  const QuicklookLayout L = quicklook_layout(spec);
  const terrain::Dem& dem = *spec.dem;
  Canvas canvas(L.width, L.height);

  // Map: hillshade grey per cell, field colour on top where the field has a value.
  const std::vector<double> shade = hillshade(dem);
  const auto& gt = dem.geo.geotransform;
  const double span = L.range_max - L.range_min;
  for (int j = 0; j < L.map.height; ++j) {
    const double row_pos = cell_position(j, L, dem.height());
    const int row = std::min(dem.height() - 1, static_cast<int>(row_pos));
    const double y = gt[3] + row_pos * gt[5];
    for (int i = 0; i < L.map.width; ++i) {
      const double col_pos = cell_position(i, L, dem.width());
      const int col = std::min(dem.width() - 1, static_cast<int>(col_pos));
      const std::size_t k = dem.index(col, row);
      const std::uint8_t grey = dem.valid[k] ? shade_grey(shade[k]) : 255;
      Rgb colour{grey, grey, grey};
      if (spec.field) {
        const RasterGrid& f = *spec.field;
        const auto& fg = f.geo.geotransform;
        const double x = gt[0] + col_pos * gt[1];
        const double fc = std::floor((x - fg[0]) / fg[1]), fr = std::floor((y - fg[3]) / fg[5]);
        if (fc >= 0 && fr >= 0 && fc < f.geo.width && fr < f.geo.height) {
          const float v = f.values[f.index(static_cast<int>(fc), static_cast<int>(fr))];
          if (v != kNodata && std::isfinite(v) && !(spec.hide_below && v < *spec.hide_below))
            colour = blend(ramp_colour(spec.ramp, (v - L.range_min) / span), colour, spec.opacity);
        }
      }
      canvas.set(L.map.x + i, L.map.y + j, colour);
    }
  }
  canvas.outline(L.map.x - 1, L.map.y - 1, L.map.width + 2, L.map.height + 2, kFrame);

  const std::string title = spec.title.empty() ? legend_title(spec) : spec.title;
  canvas.text(title, L.title.x, L.title.y, kTitleScale, kInk);

  if (spec.field) {
    canvas.text(legend_title(spec), L.legend.x, L.legend.y, kLabelScale, kInk);
    const auto& bar = L.colour_bar;
    for (int j = 0; j < bar.height; ++j) {  // top row = max
      const double t = 1.0 - static_cast<double>(j) / std::max(1, bar.height - 1);
      canvas.fill(bar.x, bar.y + j, bar.width, 1, ramp_colour(spec.ramp, t));
    }
    canvas.outline(bar.x - 1, bar.y - 1, bar.width + 2, bar.height + 2, kFrame);
    const double step = L.ticks.size() > 1 ? L.ticks[1] - L.ticks[0] : span;
    for (const double t : L.ticks) {
      const int y = bar.y + static_cast<int>(std::lround((1.0 - (t - L.range_min) / span) * (bar.height - 1)));
      canvas.fill(bar.x + bar.width, y, kTickLength, 1, kInk);
      // Centre the label's cap height (rows 0-6) on the tick.
      const int label_y = y - (detail::kGlyphHeight - 1) * kLabelScale / 2;
      canvas.text(tick_label(t, step), bar.x + bar.width + kTickLength + 6, label_y, kLabelScale, kInk);
    }
  }

  if (L.scale_bar_m > 0.0) {
    const auto& sb = L.scale_bar;
    const int bar_px = sb.width - 8 - detail::text_width(scale_label(L.scale_bar_m), kLabelScale);
    const int y = sb.y + (sb.height - kScaleBarHeight) / 2;
    // Two halves, black and white, outlined: readable on any background and shows half-lengths.
    canvas.fill(sb.x, y, bar_px / 2, kScaleBarHeight, kBlack);
    canvas.outline(sb.x, y, bar_px, kScaleBarHeight, kBlack);
    canvas.text(scale_label(L.scale_bar_m), sb.x + bar_px + 8, sb.y, kLabelScale, kInk);
  }

  // GDAL: an in-memory RGB dataset, copied by the PNG driver (which cannot Create, only copy).
  detail::ensure_gdal_registered();
  detail::GdalErrorCapture capture;
  const fs::path temporary = png.parent_path() / ("." + png.filename().string() + ".partial");
  GDALDriver* mem_driver = GetGDALDriverManager()->GetDriverByName("MEM");
  GDALDriver* png_driver = GetGDALDriverManager()->GetDriverByName("PNG");
  if (!mem_driver || !png_driver) fail_write(png, temporary, "GDAL has no MEM or PNG driver", capture);
  GDALDataset* mem = mem_driver->Create("", L.width, L.height, 3, GDT_Byte, nullptr);
  if (!mem) fail_write(png, temporary, "GDAL could not create the in-memory image", capture);
  int bands[3] = {1, 2, 3};
  const bool filled = mem->RasterIO(GF_Write, 0, 0, L.width, L.height, canvas.data(), L.width, L.height,
                                    GDT_Byte, 3, bands, 3, 3 * static_cast<GSpacing>(L.width), 1,
                                    nullptr) == CE_None;
  for (int b = 1; b <= 3; ++b)
    mem->GetRasterBand(b)->SetColorInterpretation(static_cast<GDALColorInterp>(GCI_RedBand + b - 1));
  // zlib level 3 instead of GDAL's 6: the deflate is most of a quick look's cost, and level 3
  // halves it for a file about a quarter larger (docs/decisions.md).
  char* options[] = {const_cast<char*>("ZLEVEL=3"), nullptr};
  GDALDataset* out = filled ? png_driver->CreateCopy(temporary.c_str(), mem, FALSE, options, nullptr, nullptr)
                            : nullptr;
  GDALClose(mem);
  if (!out) fail_write(png, temporary, "the PNG driver could not write the file", capture);
  GDALClose(out);
  if (CPLGetLastErrorType() >= CE_Failure) fail_write(png, temporary, "GDAL reported an error", capture);
  // GDAL may leave a PAM sidecar for the temporary name (none expected for a plain RGB copy).
  std::error_code ec;
  fs::remove(fs::path(temporary.string() + ".aux.xml"), ec);
  fs::rename(temporary, png, ec);
  if (ec) fail_write(png, temporary, "rename from the temporary file failed: " + ec.message(), capture);
}

}  // namespace sphflood::io
