// forecast.qgz: QGIS project XML written directly (the elements QGIS 3.22 reads), zipped by libzip.
#include "sphflood/io/qgis_project.hpp"

#include <zip.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/core/text.hpp"
#include "sphflood/core/utc_time.hpp"
#include "sphflood/core/xml_text.hpp"
#include "sphflood/io/raster_writer.hpp"

namespace sphflood::io {
namespace fs = std::filesystem;
using xml::escaped;

std::vector<TimeWindow> snapshot_windows(const std::vector<double>& times_s) {
  std::vector<std::int64_t> ms(times_s.size());
  std::transform(times_s.begin(), times_s.end(), ms.begin(),
                 [](double t) { return static_cast<std::int64_t>(std::llround(t * 1000.0)); });
  std::vector<TimeWindow> windows(ms.size());
  for (std::size_t k = 0; k < ms.size(); ++k) {
    // The next output time; the last snapshot holds for the gap before it (1 s if it is alone).
    const std::int64_t next = k + 1 < ms.size() ? ms[k + 1] : ms[k] + (k > 0 ? ms[k] - ms[k - 1] : 1000);
    windows[k] = {ms[k] + 1, std::max(ms[k] + 1, next - 1)};
  }
  return windows;
}

namespace {

// The CRS as QGIS reads it back: from the WKT (GDAL's), with its name.
std::string spatialrefsys(const terrain::GeoReference& grid) {
  return "<spatialrefsys><wkt>" + escaped(grid.crs_wkt) + "</wkt><description>" + escaped(grid.crs_name) +
         "</description></spatialrefsys>";
}

// A layer id from its file name. QGIS keeps a saved id only when it is longer than 10
// characters (else it makes a new one and the layer tree no longer finds the layer).
std::string layer_id(const std::string& file) {
  std::string id = "sphflood_" + file;
  for (char& c : id)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return id;
}

// A moment of the run as QGIS writes a date and time: ISO 8601 UTC, with milliseconds if any.
std::string iso_at(const QgisProject& p, std::int64_t ms) { return utc::iso8601(p.start_s * 1000 + ms); }

std::string raster_layer_xml(const QgisProject& p, const ProjectRaster& r, const fs::path& dir) {
  fs::path qml = dir / r.file;
  qml.replace_extension(".qml");
  std::ostringstream xml;
  xml << "    <maplayer type=\"raster\" styleCategories=\"AllStyleCategories\" hasScaleBasedVisibilityFlag=\"0\">\n"
      << "      <id>" << layer_id(r.file) << "</id>\n"
      << "      <datasource>./" << escaped(r.file) << "</datasource>\n"
      << "      <layername>" << escaped(r.name) << "</layername>\n"
      << "      <srs>" << spatialrefsys(p.grid) << "</srs>\n"
      << "      <provider>gdal</provider>\n"
      << "      <noData><noDataList useSrcNoData=\"1\" bandNo=\"1\"/></noData>\n";
  // mode 0: a fixed temporal range (QgsRasterLayerTemporalProperties::ModeFixedTemporalRange).
  if (r.window)
    xml << "      <temporal enabled=\"1\" mode=\"0\" fetchMode=\"0\"><fixedRange><start>"
        << iso_at(p, r.window->begin_ms) << "</start><end>" << iso_at(p, r.window->end_ms)
        << "</end></fixedRange></temporal>\n";
  xml << "    " << read_qml_pipe(qml) << "\n"
      << "      <blendMode>0</blendMode>\n"
      << "    </maplayer>\n";
  return xml.str();
}

// Points as markers outlined in black, labelled with a field, on a white halo.
std::string points_layer_xml(const QgisProject& p, const ProjectPoints& points) {
  const std::string source = "./" + escaped(points.file) + "|layername=" + escaped(points.layer);
  std::ostringstream xml;
  xml << "    <maplayer type=\"vector\" geometry=\"Point\" wkbType=\"Point\" labelsEnabled=\"1\""
      << " styleCategories=\"AllStyleCategories\" hasScaleBasedVisibilityFlag=\"0\">\n"
      << "      <id>" << layer_id(points.file) << "</id>\n"
      << "      <datasource>" << source << "</datasource>\n"
      << "      <layername>" << escaped(points.layer) << "</layername>\n"
      << "      <srs>" << spatialrefsys(p.grid) << "</srs>\n"
      << "      <provider encoding=\"UTF-8\">ogr</provider>\n"
      << "      <renderer-v2 type=\"singleSymbol\" symbollevels=\"0\" forceraster=\"0\" enableorderby=\"0\">\n"
      << "        <symbols><symbol type=\"marker\" name=\"0\" alpha=\"1\" clip_to_extent=\"1\" force_rhr=\"0\">\n"
      << "          <layer class=\"SimpleMarker\" pass=\"0\" enabled=\"1\" locked=\"0\">\n"
      << "            <prop k=\"name\" v=\"" << escaped(points.marker) << "\"/><prop k=\"size\" v=\"3\"/>\n"
      << "            <prop k=\"color\" v=\"" << escaped(points.fill)
      << "\"/><prop k=\"outline_color\" v=\"0,0,0,255\"/>\n"
      << "            <prop k=\"outline_width\" v=\"0.4\"/>\n"
      << "          </layer>\n"
      << "        </symbol></symbols>\n"
      << "      </renderer-v2>\n"
      << "      <labeling type=\"simple\"><settings calloutType=\"simple\">\n"
      << "        <text-style fieldName=\"" << escaped(points.label_field)
      << "\" fontSize=\"9\" textColor=\"0,0,0,255\">\n"
      << "          <text-buffer bufferDraw=\"1\" bufferSize=\"1\" bufferColor=\"255,255,255,255\"/>\n"
      << "        </text-style>\n"
      << "        <placement placement=\"6\" dist=\"1\"/>\n"
      << "      </settings></labeling>\n"
      << "    </maplayer>\n";
  return xml.str();
}

std::string tree_layer_xml(const std::string& id, const std::string& name, const std::string& source,
                           const char* provider, bool visible, const std::string& indent) {
  return indent + "<layer-tree-layer id=\"" + id + "\" name=\"" + escaped(name) + "\" source=\"" + source +
         "\" providerKey=\"" + provider + "\" checked=\"" + (visible ? "Qt::Checked" : "Qt::Unchecked") +
         "\" expanded=\"0\"/>\n";
}

// The layer tree: the points, then each group with its layers, top first.
std::string layer_tree_xml(const QgisProject& p) {
  std::string xml = "  <layer-tree-group>\n";
  for (const ProjectPoints& points : p.points)
    xml += tree_layer_xml(layer_id(points.file), points.layer,
                          "./" + escaped(points.file) + "|layername=" + escaped(points.layer), "ogr", true, "    ");
  for (const ProjectGroup& g : p.groups) {
    xml += "    <layer-tree-group name=\"" + escaped(g.name) + "\" checked=\"" +
           (g.visible ? "Qt::Checked" : "Qt::Unchecked") + "\" expanded=\"0\">\n";
    for (const ProjectRaster& r : g.layers)
      xml += tree_layer_xml(layer_id(r.file), r.name, "./" + escaped(r.file), "gdal", true, "      ");
    xml += "    </layer-tree-group>\n";
  }
  return xml + "  </layer-tree-group>\n";
}

// The map extent QGIS opens at: the canvas state and the project's default view.
std::string view_xml(const QgisProject& p) {
  const auto& e = p.view;
  const auto n = [](double v) { return text::format_number(v, 15); };
  std::ostringstream xml;
  xml << "  <mapcanvas name=\"theMapCanvas\">\n"
      << "    <units>" << (p.grid.geographic ? "degrees" : "meters") << "</units>\n"
      << "    <extent><xmin>" << n(e[0]) << "</xmin><ymin>" << n(e[1]) << "</ymin><xmax>" << n(e[2])
      << "</xmax><ymax>" << n(e[3]) << "</ymax></extent>\n"
      << "    <rotation>0</rotation>\n"
      << "    <destinationsrs>" << spatialrefsys(p.grid) << "</destinationsrs>\n"
      << "  </mapcanvas>\n"
      << "  <ProjectViewSettings UseProjectScales=\"0\" rotation=\"0\">\n"
      << "    <DefaultViewExtent xmin=\"" << n(e[0]) << "\" ymin=\"" << n(e[1]) << "\" xmax=\"" << n(e[2])
      << "\" ymax=\"" << n(e[3]) << "\"><srs>" << spatialrefsys(p.grid) << "</srs></DefaultViewExtent>\n"
      << "  </ProjectViewSettings>\n";
  return xml.str();
}

std::string time_settings_xml(const QgisProject& p) {
  return "  <ProjectTimeSettings frameRate=\"1\" cumulativeTemporalRange=\"0\" timeStep=\"" +
         text::format_number(p.step_s, 12) + "\" timeStepUnit=\"s\">\n    <TemporalRange><start>" +
         iso_at(p, p.range.begin_ms) + "</start><end>" + iso_at(p, p.range.end_ms) +
         "</end></TemporalRange>\n  </ProjectTimeSettings>\n";
}

}  // namespace

std::string project_xml(const QgisProject& p, const fs::path& dir) {
  std::ostringstream xml;
  xml << "<!DOCTYPE qgis PUBLIC 'http://mrcc.com/qgis.dtd' 'SYSTEM'>\n"
      << "<qgis version=\"3.22.0\" projectname=\"" << escaped(p.title) << "\">\n"
      << "  <title>" << escaped(p.title) << "</title>\n"
      << "  <projectCrs>" << spatialrefsys(p.grid) << "</projectCrs>\n"
      << layer_tree_xml(p) << "  <projectlayers>\n";
  for (const ProjectPoints& points : p.points) xml << points_layer_xml(p, points);
  for (const ProjectGroup& g : p.groups)
    for (const ProjectRaster& r : g.layers) xml << raster_layer_xml(p, r, dir);
  // QGIS reads the project CRS only with ProjectionsEnabled; relative paths resolve from the
  // project file's folder.
  xml << "  </projectlayers>\n"
      << "  <properties>\n"
      << "    <SpatialRefSys><ProjectionsEnabled type=\"int\">1</ProjectionsEnabled></SpatialRefSys>\n"
      << "    <Paths><Absolute type=\"bool\">false</Absolute></Paths>\n"
      << "  </properties>\n"
      << view_xml(p) << time_settings_xml(p) << "</qgis>\n";
  return xml.str();
}

void write_qgz(const fs::path& path, const std::string& qgs_xml) {
  const fs::path temporary = path.parent_path() / ("." + path.filename().string() + ".partial");
  const std::string entry = path.stem().string() + ".qgs";
  std::error_code ec;
  fs::remove(temporary, ec);
  const auto fail = [&](const std::string& what) {
    fs::remove(temporary, ec);
    throw Error(ExitCode::kBadInput, "cannot write the QGIS project " + path.string() + ": " + what);
  };
  int code = 0;
  zip_t* archive = zip_open(temporary.c_str(), ZIP_CREATE | ZIP_EXCL, &code);
  if (!archive) {
    zip_error_t error;
    zip_error_init_with_code(&error, code);
    const std::string message = zip_error_strerror(&error);
    zip_error_fini(&error);
    fail("libzip could not create it (" + message + ")");
  }
  // The buffer is read when zip_close writes the archive; qgs_xml outlives that call.
  zip_source_t* source = zip_source_buffer(archive, qgs_xml.data(), qgs_xml.size(), 0);
  if (!source || zip_file_add(archive, entry.c_str(), source, ZIP_FL_ENC_UTF_8) < 0) {
    const std::string message = zip_strerror(archive);
    if (source) zip_source_free(source);
    zip_discard(archive);
    fail("libzip could not add " + entry + " (" + message + ")");
  }
  if (zip_close(archive) != 0) {
    const std::string message = zip_strerror(archive);
    zip_discard(archive);
    fail("libzip could not write it (" + message + ")");
  }
  fs::rename(temporary, path, ec);
  if (ec) fail("rename from the temporary file failed: " + ec.message());
}

}  // namespace sphflood::io
