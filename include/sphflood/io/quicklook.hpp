// Quick-look PNG: a field coloured by a ramp over a grey hillshade, with title, legend, scale bar.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sphflood/io/raster_writer.hpp"
#include "sphflood/terrain/dem.hpp"

namespace sphflood::io {

// What to draw. The DEM and the field are borrowed (pointers, not copies: a DEM can be hundreds
// of MB) and must stay alive during the call.
struct QuicklookSpec {
  const terrain::Dem* dem = nullptr;  // required: hillshade, extent and scale
  // Optional: the field to colour, on the DEM grid or any grid aligned with it (e.g. the coarser
  // output grid of make_grid); kNodata (or non-finite) cells show the hillshade. Without a field
  // the image is the hillshade with title and scale bar, and no legend.
  const RasterGrid* field = nullptr;
  std::string title;       // top line, e.g. "concentration t = 600 s"
  std::string field_name;  // legend title, e.g. "concentration"
  std::string unit;        // legend title suffix "(kg m-3)"; omitted when empty
  ColourRamp ramp = ColourRamp::kConcentration;  // same colours as the .qml styles
  std::optional<double> min;                     // colour range; default: value_range(*field)
  std::optional<double> max;
  // Field values below this are not drawn (e.g. 1e-6 kg m-3 to show only the plume rather than
  // every wet cell at C = 0). Default: every value is drawn.
  std::optional<double> hide_below;
  double opacity = 1.0;     // [0, 1]: field colour over the hillshade; 1 keeps legend colours exact
  int min_map_width = 800;  // px: small grids are enlarged (nearest neighbour) to at least this
  int max_map_size = 2400;  // px: larger grids are decimated so neither side exceeds this
};

// Where write_quicklook_png puts things, in image pixels (x right, y down): for callers that
// annotate the image, and for tests.
struct QuicklookLayout {
  struct Box {
    int x = 0, y = 0, width = 0, height = 0;
  };
  int width = 0, height = 0;  // the whole image
  Box title;                  // title text
  Box map;                    // the DEM extent
  Box legend;                 // legend panel (empty without a field)
  Box colour_bar;             // the colour bar inside the legend: max at the top row
  Box scale_bar;              // scale bar and its label
  // Map pixels per DEM cell: an integer >= 1 when enlarging (`upsample`), or one map pixel per
  // `downsample` cells (both 1 at native size).
  int upsample = 1;
  int downsample = 1;
  double range_min = 0.0, range_max = 1.0;  // colour range used (after defaults)
  std::vector<double> ticks;                // legend tick values
  double scale_bar_m = 0.0;                 // scale bar length, m (local metres on a geographic DEM)
};

// The layout write_quicklook_png would use for `spec`, computed without drawing.
QuicklookLayout quicklook_layout(const QuicklookSpec& spec);

// Writes an 8-bit RGB PNG (see QuicklookLayout): the title at the top; the map (a grey
// hillshade of the DEM, lightened to grey 64-255 so colours stay readable; nodata DEM cells
// white) with the field coloured over it; a legend to its right (colour bar with 3-5 round tick
// values, titled "name (unit)"); a scale bar of a round length in m or km under the map.
// Rendered into a GDAL MEM dataset and copied with the PNG driver to a hidden temporary name in
// the destination folder, then renamed, so a crash never leaves a half-written image. Throws
// Error without writing when the spec has no DEM, a rotated grid or mismatched sizes, and Error
// (kBadInput) naming the path when GDAL or the file system fails.
void write_quicklook_png(const std::filesystem::path& png, const QuicklookSpec& spec);

// Hillshade of `dem` in [0, 1] per cell (NaN where the DEM has no value): the cosine of the angle
// between the surface normal and the direction of the sun (`azimuth_deg` clockwise from north,
// `altitude_deg` above the horizon), clamped at 0, with the slope from Horn's 3 x 3 formula as
// in gdaldem [Horn1981]; a neighbour outside the grid or without a value takes the centre value.
// Geographic (degree) DEMs use local metres per degree. Flat ground gives sin(altitude).
std::vector<double> hillshade(const terrain::Dem& dem, double azimuth_deg = 315.0,
                              double altitude_deg = 45.0);

// Colour of `ramp` at t in [0, 1] (clamped), interpolated linearly in RGB between the stops of
// the QGIS styles written by write_qml (which uses the same stops and interpolation).
std::array<std::uint8_t, 3> ramp_colour(ColourRamp ramp, double t);

// 3 to 5 round values (1, 2 or 5 times a power of ten apart) inside [min, max] for a legend;
// when no such step exists (a range much narrower than its magnitude) {min, (min+max)/2, max}.
std::vector<double> legend_ticks(double min, double max);

}  // namespace sphflood::io
