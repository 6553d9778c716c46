// Quick-look PNG: ramp colours where the field is, hillshade elsewhere, legend, scale bar, font.
#include <gtest/gtest.h>

#include <gdal_priv.h>
#include <gdal_utils.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>

#include "../../../src/io/bitmap_font.hpp"
#include "sphflood/core/error.hpp"
#include "sphflood/io/quicklook.hpp"
#include "support/raster_files.hpp"
#include "support/temp_dirs.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::fresh_dir;
namespace fs = std::filesystem;
using Rgb = std::array<std::uint8_t, 3>;

struct Image {
  int width = 0, height = 0, bands = 0;
  std::string driver;
  std::vector<std::uint8_t> rgb;  // interleaved
  Rgb at(int x, int y) const {
    const std::size_t k = 3 * (static_cast<std::size_t>(y) * width + x);
    return {rgb[k], rgb[k + 1], rgb[k + 2]};
  }
};

Image read_png(const fs::path& path) {
  GDALAllRegister();
  Image im;
  GDALDataset* ds = GDALDataset::Open(path.c_str(), GDAL_OF_RASTER);
  if (!ds) return im;
  im.width = ds->GetRasterXSize();
  im.height = ds->GetRasterYSize();
  im.bands = ds->GetRasterCount();
  im.driver = ds->GetDriver()->GetDescription();
  im.rgb.resize(3ull * im.width * im.height);
  int bands[3] = {1, 2, 3};
  EXPECT_EQ(ds->RasterIO(GF_Read, 0, 0, im.width, im.height, im.rgb.data(), im.width, im.height, GDT_Byte,
                         3, bands, 3, 3 * static_cast<GSpacing>(im.width), 1, nullptr),
            CE_None);
  GDALClose(ds);
  return im;
}

// 120 x 70 cells of 10 m: a slope rising to the south-east plus a hill, a nodata block in the
// north-west corner; a UTM-like position.
terrain::Dem synthetic_dem() {
  terrain::Dem dem = terrain::Dem::from_function(120, 70, 10.0, [](double x, double y) {
    return 2700.0 + 0.05 * x - 0.03 * y + 40.0 * std::exp(-((x - 800) * (x - 800) + (y - 300) * (y - 300)) / 2e4);
  });
  dem.geo.geotransform[0] += 500000.0;
  dem.geo.geotransform[3] += 4400000.0;
  dem.geo.set_origin_lower_left();
  for (int r = 0; r < 10; ++r)
    for (int c = 0; c < 15; ++c) dem.valid[dem.index(c, r)] = 0;
  return dem;
}

// A concentration plume (Gaussian, 0 - 2 kg m-3) in the middle, nodata where it is below 0.05.
io::RasterGrid plume_on(const terrain::GeoReference& grid_geo, double resolution) {
  io::RasterGrid field = io::make_grid(grid_geo, resolution);
  for (int r = 0; r < field.geo.height; ++r)
    for (int c = 0; c < field.geo.width; ++c) {
      const Vec2 p = field.geo.cell_centre_map(c, r);
      const double dx = p.x() - (500000.0 + 500.0), dy = p.y() - (4400000.0 + 350.0);
      const double v = 2.0 * std::exp(-(dx * dx + dy * dy) / (2.0 * 150.0 * 150.0));
      field.values[field.index(c, r)] = v < 0.05 ? io::kNodata : static_cast<float>(v);
    }
  return field;
}

bool near(const Rgb& a, const Rgb& b, int tolerance = 1) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(a[k]) - int(b[k])) > tolerance) return false;
  return true;
}

std::string describe(const Rgb& c) {
  return "(" + std::to_string(c[0]) + "," + std::to_string(c[1]) + "," + std::to_string(c[2]) + ")";
}

// Pixel at the centre of the block that shows DEM cell (col, row).
std::pair<int, int> pixel_of_cell(const io::QuicklookLayout& L, int col, int row) {
  return {L.map.x + col * L.upsample + L.upsample / 2, L.map.y + row * L.upsample + L.upsample / 2};
}

void check_field_image(const terrain::Dem& dem, const io::RasterGrid& field, const fs::path& png) {
  io::QuicklookSpec spec;
  spec.dem = &dem;
  spec.field = &field;
  spec.title = "concentration t = 600 s";
  spec.field_name = "concentration";
  spec.unit = "kg m-3";
  spec.ramp = io::ColourRamp::kConcentration;
  io::write_quicklook_png(png, spec);
  const io::QuicklookLayout L = io::quicklook_layout(spec);

  // A valid PNG by its signature, opened by GDAL's PNG driver, 8-bit RGB at the layout's size.
  {
    std::ifstream in(png, std::ios::binary);
    char signature[8] = {};
    in.read(signature, 8);
    EXPECT_EQ(std::string(signature, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  }
  const Image im = read_png(png);
  ASSERT_EQ(im.driver, "PNG");
  EXPECT_TRUE(im.bands == 3 || im.bands == 4);
  EXPECT_EQ(im.width, L.width);
  EXPECT_EQ(im.height, L.height);
  EXPECT_GE(L.map.width, 800);  // 120 cells enlarged
  EXPECT_EQ(L.map.width, 120 * L.upsample);
  EXPECT_EQ(L.range_min, io::value_range(field).first);
  EXPECT_EQ(L.range_max, io::value_range(field).second);

  // Every DEM cell: the ramp colour of the field cell under it, else the hillshade grey, else
  // white for DEM nodata.
  const std::vector<double> shade = io::hillshade(dem);
  int coloured = 0, grey = 0, white = 0;
  for (int row = 0; row < dem.height(); ++row)
    for (int col = 0; col < dem.width(); ++col) {
      const auto [x, y] = pixel_of_cell(L, col, row);
      const Rgb got = im.at(x, y);
      const Vec2 p = dem.geo.cell_centre_map(col, row);
      const Vec2 fp = field.geo.pixel_of_local(field.geo.to_local(p));
      const float v = field.values[field.index(int(fp.x()), int(fp.y()))];
      const std::size_t k = dem.index(col, row);
      if (v != io::kNodata) {
        const Rgb want = io::ramp_colour(spec.ramp, (v - L.range_min) / (L.range_max - L.range_min));
        ASSERT_TRUE(near(got, want)) << col << "," << row << " " << describe(got) << " want " << describe(want);
        ++coloured;
      } else if (dem.valid[k]) {
        const int g = static_cast<int>(std::lround(64.0 + 191.0 * shade[k]));
        ASSERT_TRUE(near(got, Rgb{std::uint8_t(g), std::uint8_t(g), std::uint8_t(g)}))
            << col << "," << row << " " << describe(got) << " want grey " << g;
        ++grey;
      } else {
        ASSERT_EQ(got, (Rgb{255, 255, 255})) << col << "," << row;
        ++white;
      }
    }
  EXPECT_GT(coloured, 200);
  EXPECT_GT(grey, 1000);
  EXPECT_EQ(white, 150);

  // Legend: right of the map, the colour bar runs from the ramp's max colour (top) to its min
  // colour (bottom), and the panel has text (dark pixels) beside the bar.
  EXPECT_GT(L.legend.x, L.map.x + L.map.width);
  const auto& bar = L.colour_bar;
  const int mid = bar.x + bar.width / 2;
  EXPECT_TRUE(near(im.at(mid, bar.y), io::ramp_colour(spec.ramp, 1.0)));
  EXPECT_TRUE(near(im.at(mid, bar.y + bar.height - 1), io::ramp_colour(spec.ramp, 0.0)));
  int dark = 0;
  for (int y = L.legend.y; y < L.legend.y + L.legend.height; ++y)
    for (int x = bar.x + bar.width + 1; x < L.legend.x + L.legend.width; ++x)
      dark += im.at(x, y)[0] < 100;
  EXPECT_GT(dark, 200);
  EXPECT_GE(L.ticks.size(), 3u);
  EXPECT_LE(L.ticks.size(), 5u);

  // Scale bar: black pixels under the map, a round length below the map width.
  int black = 0;
  for (int y = L.scale_bar.y; y < L.scale_bar.y + L.scale_bar.height; ++y)
    for (int x = L.scale_bar.x; x < L.scale_bar.x + L.scale_bar.width; ++x) black += im.at(x, y) == Rgb{0, 0, 0};
  EXPECT_GT(black, 100);
  EXPECT_EQ(L.scale_bar_m, 200.0);  // 1200 m wide map: a fifth is 240 m, rounded down to 200 m

  // Title: ink in the title box, background around it.
  int ink = 0;
  for (int y = L.title.y; y < L.title.y + L.title.height; ++y)
    for (int x = L.title.x; x < L.title.x + L.title.width; ++x) ink += im.at(x, y)[0] < 100;
  EXPECT_GT(ink, 300);
  EXPECT_EQ(im.at(2, 2), (Rgb{255, 255, 255}));

  // Only the image in the folder: the temporary was renamed, no sidecar left.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(png.parent_path())) names.push_back(entry.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{png.filename().string()});
}

TEST(Quicklook, FieldOnTheDemGridOverHillshade) {
  const auto dir = fresh_dir("quicklook_same_grid");
  const terrain::Dem dem = synthetic_dem();
  check_field_image(dem, plume_on(dem.geo, 0.0), dir / "concentration_t000600.png");
}

TEST(Quicklook, FieldOnACoarserAlignedGrid) {
  const auto dir = fresh_dir("quicklook_coarse");
  const terrain::Dem dem = synthetic_dem();
  const io::RasterGrid field = plume_on(dem.geo, 30.0);  // 3 x 3 DEM cells per field cell
  ASSERT_EQ(field.geo.width, 40);
  check_field_image(dem, field, dir / "coarse.png");
}

TEST(Quicklook, HillshadeMatchesGdaldem) {
  const auto dir = fresh_dir("quicklook_hillshade");
  const terrain::Dem dem = synthetic_dem();
  sphflood::testing::RasterSpec spec;
  spec.width = dem.width();
  spec.height = dem.height();
  spec.gt = dem.geo.geotransform;
  spec.epsg = 32613;
  spec.type = GDT_Float64;
  sphflood::testing::write_raster(dir / "dem.tif", spec,
                                  [&](int c, int r) { return dem.elevation[dem.index(c, r)]; });
  GDALDatasetH src = GDALOpen((dir / "dem.tif").c_str(), GA_ReadOnly);
  ASSERT_NE(src, nullptr);
  char* args[] = {const_cast<char*>("-of"), const_cast<char*>("MEM"), nullptr};
  GDALDEMProcessingOptions* options = GDALDEMProcessingOptionsNew(args, nullptr);
  int usage_error = 0;
  GDALDatasetH out = GDALDEMProcessing("", src, "hillshade", nullptr, options, &usage_error);
  GDALDEMProcessingOptionsFree(options);
  ASSERT_NE(out, nullptr);
  std::vector<std::uint8_t> gdal(dem.cell_count());
  ASSERT_EQ(GDALRasterIO(GDALGetRasterBand(out, 1), GF_Read, 0, 0, dem.width(), dem.height(), gdal.data(),
                         dem.width(), dem.height(), GDT_Byte, 0, 0),
            CE_None);
  GDALClose(out);
  GDALClose(src);

  // gdaldem writes 1 + 254 cos (0 reserved for nodata at the edges); the whole DEM is used here.
  terrain::Dem all = dem;
  std::fill(all.valid.begin(), all.valid.end(), 1);
  const std::vector<double> ours = io::hillshade(all);
  double worst = 0.0;
  for (int r = 1; r + 1 < dem.height(); ++r)
    for (int c = 1; c + 1 < dem.width(); ++c) {
      const std::size_t k = dem.index(c, r);
      worst = std::max(worst, std::abs(1.0 + 254.0 * ours[k] - gdal[k]));
    }
  EXPECT_LE(worst, 1.0);  // byte rounding

  // Flat ground: sin(45 deg); a slope facing the sun (descending to the north-west) is lit almost
  // head-on, one facing away is in full shadow.
  const auto flat = io::hillshade(terrain::Dem::from_function(5, 5, 2.0, [](double, double) { return 3.0; }));
  EXPECT_NEAR(flat[12], std::sqrt(0.5), 1e-15);
  const auto nw = io::hillshade(terrain::Dem::from_function(5, 5, 2.0, [](double x, double y) { return x - y; }));
  const auto se = io::hillshade(terrain::Dem::from_function(5, 5, 2.0, [](double x, double y) { return -x + y; }));
  EXPECT_GT(nw[12], 0.9);
  EXPECT_EQ(se[12], 0.0);
}

TEST(Quicklook, RampColoursAreTheQmlColours) {
  const auto dir = fresh_dir("quicklook_qml");
  for (const auto ramp : {io::ColourRamp::kConcentration, io::ColourRamp::kDepth, io::ColourRamp::kElevation,
                          io::ColourRamp::kSlope, io::ColourRamp::kTime, io::ColourRamp::kHazard}) {
    io::write_qml(dir / "r.tif", ramp, 0.0, 1.0);
    std::ifstream in(dir / "r.qml");
    std::stringstream s;
    s << in.rdbuf();
    const std::string xml = s.str();
    const std::regex item(R"re(<item alpha="255" value="([^"]+)" label="[^"]*" color="#([0-9a-f]{6})"/>)re");
    int items = 0;
    for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item); it != std::sregex_iterator(); ++it) {
      const double t = std::stod((*it)[1].str());
      const unsigned long rgb = std::stoul((*it)[2].str(), nullptr, 16);
      const Rgb want{std::uint8_t(rgb >> 16), std::uint8_t((rgb >> 8) & 0xff), std::uint8_t(rgb & 0xff)};
      EXPECT_EQ(io::ramp_colour(ramp, t), want) << static_cast<int>(ramp) << " at " << t;
      ++items;
    }
    EXPECT_GE(items, 3);
  }
  // Between stops: linear interpolation; outside [0, 1]: the end colours (QGIS clip = 0).
  EXPECT_EQ(io::ramp_colour(io::ColourRamp::kSlope, 0.25), (Rgb{0xfe, 0xc6, 0xac}));
  EXPECT_EQ(io::ramp_colour(io::ColourRamp::kSlope, -3.0), (Rgb{255, 255, 255}));
  EXPECT_EQ(io::ramp_colour(io::ColourRamp::kSlope, 7.0), (Rgb{0x7f, 0, 0}));
}

TEST(Quicklook, LegendTicksAreRoundAndInside) {
  EXPECT_EQ(io::legend_ticks(0.0, 1.0), (std::vector<double>{0.0, 0.5, 1.0}));
  EXPECT_EQ(io::legend_ticks(0.0, 2.0), (std::vector<double>{0.0, 1.0, 2.0}));
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
           {0.0, 0.9}, {0.01, 1.49}, {2700.3, 2812.9}, {-3.0, 7.0}, {1e-7, 3.3e-5}, {0.13, 0.17}, {0.0, 600.0}}) {
    const auto ticks = io::legend_ticks(lo, hi);
    EXPECT_GE(ticks.size(), 3u) << lo << " " << hi;
    EXPECT_LE(ticks.size(), 5u) << lo << " " << hi;
    for (const double t : ticks) {
      EXPECT_GE(t, lo);
      EXPECT_LE(t, hi);
    }
  }
}

TEST(Quicklook, FontCoversTheLabelCharacters) {
  const std::string needed =
      "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz.,-+=/^()%: ";
  for (const char c : needed) EXPECT_TRUE(io::detail::has_glyph(c)) << c;
  // Every glyph but the space has ink, and distinct characters look different.
  std::set<std::string> shapes;
  for (const char c : needed) {
    std::string bits;
    for (int r = 0; r < io::detail::kGlyphHeight; ++r)
      for (int col = 0; col < io::detail::kGlyphWidth; ++col) bits += io::detail::glyph_pixel(c, col, r) ? '#' : '.';
    if (c != ' ') {
      EXPECT_NE(bits.find('#'), std::string::npos) << c;
    }
    EXPECT_TRUE(shapes.insert(bits).second) << "glyph for '" << c << "' duplicates another";
  }
  EXPECT_EQ(io::detail::text_width("ab", 2), (2 * 6 - 1) * 2);
  EXPECT_FALSE(io::detail::has_glyph('\x01'));  // unknown: drawn as '?'
  EXPECT_TRUE(io::detail::glyph_pixel('\x01', 1, 0));
}

TEST(Quicklook, HillshadeOnlyLargeGridAndErrors) {
  const auto dir = fresh_dir("quicklook_misc");
  // No field: hillshade with title and scale bar, no legend.
  const terrain::Dem dem = synthetic_dem();
  io::QuicklookSpec spec;
  spec.dem = &dem;
  spec.title = "terrain";
  io::write_quicklook_png(dir / "terrain.png", spec);
  EXPECT_EQ(io::quicklook_layout(spec).legend.width, 0);
  EXPECT_EQ(read_png(dir / "terrain.png").width, io::quicklook_layout(spec).width);

  // A grid wider than max_map_size is decimated, not enlarged.
  const terrain::Dem wide = terrain::Dem::from_function(5000, 40, 1.0, [](double x, double) { return x; });
  spec.dem = &wide;
  const io::QuicklookLayout L = io::quicklook_layout(spec);
  EXPECT_EQ(L.downsample, 3);
  EXPECT_EQ(L.map.width, 1667);

  // A tall, narrow grid is not enlarged past max_map_size.
  const terrain::Dem tall = terrain::Dem::from_function(10, 1000, 1.0, [](double, double y) { return y; });
  spec.dem = &tall;
  EXPECT_LE(io::quicklook_layout(spec).map.height, spec.max_map_size);

  spec.dem = nullptr;
  EXPECT_THROW(io::write_quicklook_png(dir / "none.png", spec), Error);
  spec.dem = &dem;
  try {
    io::write_quicklook_png("/nonexistent_dir_sphflood/q.png", spec);
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_sphflood/q.png"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "none.png"));
}

}  // namespace
