// forecast.qgz's writer: snapshot windows, the project XML (relative paths, styles, times), the zip.
#include <gtest/gtest.h>
#include <zip.h>

#include <fstream>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/utc_time.hpp"
#include "sphflood/io/qgis_project.hpp"
#include "sphflood/io/raster_writer.hpp"
#include "support/temp_dirs.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::fresh_dir;

std::vector<std::pair<std::int64_t, std::int64_t>> pairs(const std::vector<io::TimeWindow>& w) {
  std::vector<std::pair<std::int64_t, std::int64_t>> out;
  for (const auto& x : w) out.emplace_back(x.begin_ms, x.end_ms);
  return out;
}

TEST(SnapshotWindows, EachHoldsBetweenItsTimeAndTheNextAMillisecondInside) {
  using P = std::vector<std::pair<std::int64_t, std::int64_t>>;
  EXPECT_EQ(pairs(io::snapshot_windows({0.0, 60.0, 120.0})), (P{{1, 59999}, {60001, 119999}, {120001, 179999}}));
  // A duration that is no multiple of the interval: the last gap is shorter, and so is its window.
  EXPECT_EQ(pairs(io::snapshot_windows({0.0, 60.0, 100.0})), (P{{1, 59999}, {60001, 99999}, {100001, 139999}}));
  EXPECT_EQ(pairs(io::snapshot_windows({0.0, 0.25, 0.5})), (P{{1, 249}, {251, 499}, {501, 749}}));
  EXPECT_EQ(pairs(io::snapshot_windows({5.0})), (P{{5001, 5999}}));
  // Closer than 2 ms: a window is the millisecond after its time instead of running backwards.
  EXPECT_EQ(pairs(io::snapshot_windows({0.0, 0.0014})), (P{{1, 1}, {2, 2}}));
}

// A project of two snapshots and a DEM whose .qml files lie in `dir`.
io::QgisProject two_snapshots(const std::filesystem::path& dir) {
  io::write_qml(dir / "depth_t000000.tif", io::ColourRamp::kDepth, 0.0, 2.0);
  io::write_qml(dir / "depth_t000060.tif", io::ColourRamp::kDepth, 0.0, 3.5);
  io::write_hillshade_qml(dir / "dem.tif");
  io::QgisProject p;
  p.title = "rivers & dams";
  p.grid.width = 10;
  p.grid.height = 5;
  p.grid.geotransform = {460000.0, 20.0, 0.0, 4441000.0, 0.0, -20.0};
  p.grid.crs_wkt = "PROJCRS[\"WGS 84 / UTM zone 13N\"]";
  p.grid.crs_name = "WGS 84 / UTM zone 13N";
  p.view = p.grid.extent();
  p.start_s = utc::parse_iso8601("2026-12-25T14:30:00Z", "t");
  const auto w = io::snapshot_windows({0.0, 60.0});
  p.range = {0, w.back().end_ms + 1};
  p.step_s = 60.0;
  p.points = {io::ProjectPoints{"gauges.gpkg", "gauges", "name"}};
  p.groups = {{"depth", true, {{"depth_t000060.tif", "depth, t = 60 s", w[1]}, {"depth_t000000.tif", "depth, t = 0 s", w[0]}}},
              {"terrain", true, {{"dem.tif", "DEM hillshade", std::nullopt}}}};
  return p;
}

TEST(ProjectXml, PathsAreRelativeAndStylesAreTheQmlFiles) {
  const auto dir = fresh_dir("qgis_project_xml");
  const std::string xml = io::project_xml(two_snapshots(dir), dir);
  EXPECT_NE(xml.find("<datasource>./depth_t000060.tif</datasource>"), std::string::npos);
  EXPECT_NE(xml.find("<datasource>./gauges.gpkg|layername=gauges</datasource>"), std::string::npos);
  EXPECT_EQ(xml.find(dir.string()), std::string::npos) << "an absolute path in the project";
  EXPECT_NE(xml.find("<Absolute type=\"bool\">false</Absolute>"), std::string::npos);
  // Each layer carries its own .qml's pipe: the two depth ramps differ, the DEM is a hillshade.
  EXPECT_NE(xml.find(io::read_qml_pipe(dir / "depth_t000060.qml")), std::string::npos);
  EXPECT_NE(xml.find(io::read_qml_pipe(dir / "depth_t000000.qml")), std::string::npos);
  EXPECT_NE(xml.find(io::read_qml_pipe(dir / "dem.qml")), std::string::npos);
  EXPECT_NE(io::read_qml_pipe(dir / "depth_t000060.qml"), io::read_qml_pipe(dir / "depth_t000000.qml"));
  EXPECT_NE(xml.find("type=\"hillshade\""), std::string::npos);
  // Names are escaped; the CRS is the grid's WKT (escaped quotes), in the project and each layer.
  EXPECT_NE(xml.find("<title>rivers &amp; dams</title>"), std::string::npos);
  EXPECT_NE(xml.find("<projectCrs><spatialrefsys><wkt>PROJCRS[&quot;WGS 84 / UTM zone 13N&quot;]</wkt>"),
            std::string::npos);
}

TEST(ProjectXml, TimesAreCalendarTimesFromTheStart) {
  const auto dir = fresh_dir("qgis_project_times");
  const std::string xml = io::project_xml(two_snapshots(dir), dir);
  EXPECT_NE(xml.find("<start>2026-12-25T14:31:00.001Z</start><end>2026-12-25T14:31:59.999Z</end>"), std::string::npos);
  EXPECT_NE(xml.find("<start>2026-12-25T14:30:00.001Z</start><end>2026-12-25T14:30:59.999Z</end>"), std::string::npos);
  EXPECT_NE(xml.find("timeStep=\"60\" timeStepUnit=\"s\""), std::string::npos);
  EXPECT_NE(xml.find("<TemporalRange><start>2026-12-25T14:30:00Z</start><end>2026-12-25T14:32:00Z</end>"),
            std::string::npos);
  // The DEM is no temporal layer: it shows in every frame.
  const auto dem = xml.find("<datasource>./dem.tif</datasource>");
  ASSERT_NE(dem, std::string::npos);
  EXPECT_EQ(xml.find("<temporal", dem), std::string::npos);
}

TEST(ProjectXml, LayerIdsAreLongEnoughForQgisToKeep) {
  const auto dir = fresh_dir("qgis_project_ids");
  const std::string xml = io::project_xml(two_snapshots(dir), dir);
  for (std::size_t at = xml.find("<id>"); at != std::string::npos; at = xml.find("<id>", at + 1)) {
    const auto end = xml.find("</id>", at);
    EXPECT_GT(end - at - 4, 10u) << xml.substr(at, end - at);
  }
  EXPECT_NE(xml.find("id=\"sphflood_depth_t000060_tif\""), std::string::npos);
}

TEST(ProjectXml, AMissingStyleNamesTheFile) {
  const auto dir = fresh_dir("qgis_project_missing_qml");
  io::QgisProject p = two_snapshots(dir);
  std::filesystem::remove(dir / "depth_t000000.qml");
  try {
    io::project_xml(p, dir);
    FAIL() << "no error for a missing .qml";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("depth_t000000.qml"), std::string::npos) << e.what();
  }
}

std::string read_entry(const std::filesystem::path& qgz, const std::string& name) {
  int code = 0;
  zip_t* z = zip_open(qgz.c_str(), ZIP_RDONLY, &code);
  if (!z) return "<no zip>";
  std::string text = "<no entry>";
  zip_stat_t st;
  if (zip_get_num_entries(z, 0) == 1 && zip_stat(z, name.c_str(), 0, &st) == 0) {
    zip_file_t* f = zip_fopen(z, name.c_str(), 0);
    text.assign(st.size, '\0');
    if (!f || zip_fread(f, text.data(), st.size) != static_cast<zip_int64_t>(st.size)) text = "<unreadable>";
    if (f) zip_fclose(f);
  }
  zip_close(z);
  return text;
}

TEST(WriteQgz, AZipHoldingTheQgsUnderTheProjectsStem) {
  const auto dir = fresh_dir("qgis_project_zip");
  const std::string xml = io::project_xml(two_snapshots(dir), dir);
  io::write_qgz(dir / "forecast.qgz", xml);
  EXPECT_EQ(read_entry(dir / "forecast.qgz", "forecast.qgs"), xml);
  EXPECT_FALSE(std::filesystem::exists(dir / ".forecast.qgz.partial"));
  // Written again, the project is replaced whole.
  io::write_qgz(dir / "forecast.qgz", "<qgis/>");
  EXPECT_EQ(read_entry(dir / "forecast.qgz", "forecast.qgs"), "<qgis/>");
}

TEST(WriteQgz, AFolderThatIsNotThereIsAClearError) {
  const auto dir = fresh_dir("qgis_project_zip_missing") / "not_there";
  try {
    io::write_qgz(dir / "forecast.qgz", "<qgis/>");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "forecast.qgz").string()), std::string::npos) << e.what();
  }
}

}  // namespace
