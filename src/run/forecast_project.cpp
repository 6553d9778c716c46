// The run's QGIS project: the layers and times of forecast.qgz, handed to io::write_qgz.
#include "forecast_project.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "sphflood/core/text.hpp"
#include "sphflood/io/qgis_project.hpp"
#include "sphflood/io/raster_writer.hpp"

namespace sphflood::run::detail {
namespace fs = std::filesystem;

namespace {

// dem.tif: the elevations the run used, nodata where the DEM has none, drawn as a hillshade.
void write_dem(const fs::path& dir, const terrain::Dem& dem) {
  io::RasterGrid grid;
  grid.geo = dem.geo;
  grid.values.resize(dem.cell_count());
  for (std::size_t k = 0; k < grid.values.size(); ++k)
    grid.values[k] = dem.valid[k] ? static_cast<float>(dem.elevation[k]) : io::kNodata;
  io::write_geotiff(dir / "dem.tif", grid, {"bed elevation (the DEM as the run read it)", "m"});
  io::write_hillshade_qml(dir / "dem.tif");
}

// One series of snapshots (<field>_<tag>.tif), the latest first, each in its window.
io::ProjectGroup series(const std::string& field, bool visible, const RunFiles& run,
                        const std::vector<io::TimeWindow>& windows) {
  io::ProjectGroup g{field, visible, {}};
  for (std::size_t k = run.output_times.size(); k-- > 0;) {
    const double t = run.output_times[k];
    g.layers.push_back({field + "_" + run.tag(t) + ".tif", field + ", t = " + text::format_number(t, 10) + " s",
                        windows[k]});
  }
  return g;
}

// The cells ever wet, as a map extent with a quarter of their size (at least ten cells) around
// them, within the grid; the whole grid if none.
std::array<double, 4> flooded_extent(const terrain::GeoReference& grid, const std::vector<double>& max_depth) {
  int c0 = grid.width, c1 = -1, r0 = grid.height, r1 = -1;
  for (int row = 0; row < grid.height; ++row)
    for (int col = 0; col < grid.width; ++col)
      if (!std::isnan(max_depth[static_cast<std::size_t>(row) * grid.width + col]))
        c0 = std::min(c0, col), c1 = std::max(c1, col), r0 = std::min(r0, row), r1 = std::max(r1, row);
  if (c1 < 0) return grid.extent();
  const int mc = std::max(10, (c1 - c0 + 1) / 4), mr = std::max(10, (r1 - r0 + 1) / 4);
  c0 = std::max(0, c0 - mc), c1 = std::min(grid.width - 1, c1 + mc);
  r0 = std::max(0, r0 - mr), r1 = std::min(grid.height - 1, r1 + mr);
  const auto& gt = grid.geotransform;
  const auto [x0, x1] = std::minmax({gt[0] + c0 * gt[1], gt[0] + (c1 + 1) * gt[1]});
  const auto [y0, y1] = std::minmax({gt[3] + r0 * gt[5], gt[3] + (r1 + 1) * gt[5]});
  return {x0, y0, x1, y1};
}

io::ProjectGroup envelopes() {
  io::ProjectGroup g{"envelopes", false, {}};
  for (const char* name : {"max_depth", "max_level", "flood_arrival_time", "max_concentration", "arrival_time",
                           "time_of_max_concentration", "max_depth_velocity", "hazard_class"})
    g.layers.push_back({std::string(name) + ".tif", name, std::nullopt});
  return g;
}

}  // namespace

void write_forecast_project(const fs::path& dir, const RunFiles& run) {
  write_dem(dir, *run.dem);
  io::QgisProject p;
  p.title = "sphflood forecast on " + fs::path(run.dem->source).filename().string() +
            (run.note.empty() ? "" : " (" + run.note + ")");
  p.grid = run.dem->geo;
  p.view = flooded_extent(run.grid, *run.max_depth);
  p.start_s = run.start_s;
  const auto windows = io::snapshot_windows(run.output_times);
  p.range = {0, windows.empty() ? 0 : windows.back().end_ms + 1};
  p.step_s = run.every;
  if (run.gauges) p.points.push_back({"gauges.gpkg", "gauges", "name"});
  if (run.receptors) p.points.push_back({"receptors.gpkg", "receptors", "name", "square", "220,40,40,255"});
  p.groups = {series("concentration", true, run, windows), series("depth", true, run, windows),
              series("speed", false, run, windows), envelopes(),
              io::ProjectGroup{"terrain", true, {{"dem.tif", "DEM hillshade", std::nullopt}}}};
  io::write_qgz(dir / "forecast.qgz", io::project_xml(p, dir));
}

}  // namespace sphflood::run::detail
