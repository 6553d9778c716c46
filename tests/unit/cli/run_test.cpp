// `sphflood run` end to end as a user runs it: georeferenced outputs, bounds, mass balance,
// interrupt + resume identity, and every bad input refused before anything is written.
#include <gdal_priv.h>
#include <ogrsf_frmts.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"
#include "support/valley_scene.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood::testing;

using Result = CliResult;
using Raster = RasterData;
Result run(const std::string& args) { return run_cli(args); }
Raster read(const fs::path& path) { return read_raster(path); }
nlohmann::json summary(const fs::path& out) { return read_summary(out); }

// One variable of forecast.nc as GDAL's netCDF driver reads it: a band per time.
struct NetcdfVariable {
  std::array<double, 6> gt{};
  std::string epsg, units;
  double nodata = 0.0;
  std::vector<double> times;               // NETCDF_DIM_time of each band
  std::vector<std::vector<float>> bands;  // row-major, north row first
};

NetcdfVariable read_netcdf(const fs::path& nc, const std::string& variable) {
  GDALAllRegister();
  NetcdfVariable v;
  const std::string name = "NETCDF:\"" + nc.string() + "\":" + variable;
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(name.c_str(), GA_ReadOnly));
  if (!ds) return v;
  ds->GetGeoTransform(v.gt.data());
  if (const OGRSpatialReference* srs = ds->GetSpatialRef())
    if (const char* code = srs->GetAuthorityCode(nullptr)) v.epsg = code;
  const int w = ds->GetRasterXSize(), h = ds->GetRasterYSize();
  for (int b = 1; b <= ds->GetRasterCount(); ++b) {
    GDALRasterBand* band = ds->GetRasterBand(b);
    v.nodata = band->GetNoDataValue();
    v.units = band->GetUnitType();
    const char* t = band->GetMetadataItem("NETCDF_DIM_time");
    v.times.push_back(t ? std::atof(t) : -1.0);
    std::vector<float> values(static_cast<std::size_t>(w) * h);
    if (band->RasterIO(GF_Read, 0, 0, w, h, values.data(), w, h, GDT_Float32, 0, 0) != CE_None) values.clear();
    v.bands.push_back(std::move(values));
  }
  GDALClose(ds);
  return v;
}

// The valley (support/valley_scene.hpp: 5 m cells falling to the east with parabolic sides) with
// a nodata block on the floodplain; its reservoir filled to 100.5 m behind the dam at x = 500150 m.
class Run : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_test_dir("run_");
    out_ = dir_ / "out";
    spec_ = valley_spec();
    spec_.has_nodata = true;
    write_raster(dir_ / "dem.tif", spec_, [](int c, int r) {
      const double x = (c + 0.5) * 5.0, y = 200.0 - (r + 0.5) * 5.0;
      if (x > 300.0 && x < 320.0 && y > 90.0 && y < 110.0) return -9999.0;  // a building
      return valley_elevation(c, r);
    });
  }
  std::string base(const std::string& duration = "40", const std::string& every = "20") const {
    return "--dem " + (dir_ / "dem.tif").string() + kValleyReservoirFlags +
           " --source 500120,4400100,20,2 --duration " + duration + " --output-every " + every +
           " --gauge G1,500250,4400100 --quiet";
  }
  fs::path dir_, out_;
  RasterSpec spec_;
};

TEST_F(Run, WritesGeoreferencedBoundedOutputsWithClosedBalances) {
  const Result r = run(base() + " --out " + out_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  for (const char* name : {"concentration_t000000.tif", "concentration_t000040.tif", "depth_t000020.tif",
                           "speed_t000040.tif", "max_concentration.tif", "max_depth.tif", "arrival_time.tif",
                           "time_of_max_concentration.tif", "flood_arrival_time.tif", "max_level.tif",
                           "concentration_t000040.qml", "summary.json", "resolved_scene.toml", "gauges.csv",
                           "particles_t000040.h5", "particles_t000040.xdmf", "concentration_t000040.png",
                           "max_concentration.png", "arrival_time.png", "max_depth.png", "forecast.nc",
                           "gauges.gpkg", "forecast.qgz", "dem.tif", "dem.qml"})
    EXPECT_TRUE(fs::exists(out_ / name)) << name;
  for (const auto& e : fs::directory_iterator(out_))  // no temporary left behind
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  EXPECT_FALSE(fs::exists(out_ / "checkpoint.h5"));  // removed once the run completed
  const Raster dem = read(dir_ / "dem.tif");
  for (const char* name : {"concentration_t000040.tif", "depth_t000040.tif", "max_concentration.tif"}) {
    const Raster c = read(out_ / name);
    EXPECT_EQ(c.epsg, "32613") << name;
    EXPECT_EQ(c.gt, dem.gt) << name;
    EXPECT_EQ(c.width, dem.width);
    EXPECT_EQ(c.nodata, -9999.0);
  }
  // 0 <= C <= C0 = 2, and nodata exactly where the depth raster is dry (same wet mask).
  for (const char* t : {"t000000", "t000020", "t000040"}) {
    const Raster c = read(out_ / (std::string("concentration_") + t + ".tif"));
    const Raster d = read(out_ / (std::string("depth_") + t + ".tif"));
    std::size_t wet = 0;
    for (std::size_t k = 0; k < c.values.size(); ++k) {
      ASSERT_EQ(c.values[k] == -9999.0f, d.values[k] == -9999.0f) << t << " cell " << k;
      if (c.values[k] == -9999.0f) continue;
      ++wet;
      ASSERT_GE(c.values[k], 0.0f);
      ASSERT_LE(c.values[k], 2.0f);
      ASSERT_GE(d.values[k], 0.001f);  // output.dry_depth_m
    }
    EXPECT_GT(wet, 100u) << t;
  }
  // Each snapshot series is styled on one range, [0, the largest value of its snapshots], so a
  // colour of the time slider means one depth (speed, C) in every frame.
  for (const char* series : {"depth", "speed"}) {
    float top = 0.0f;
    for (const char* t : {"t000000", "t000020", "t000040"})
      for (const float v : read(out_ / (std::string(series) + "_" + t + ".tif")).values) top = std::max(top, v);
    for (const char* t : {"t000000", "t000020", "t000040"}) {
      std::ifstream qml(out_ / (std::string(series) + "_" + t + ".qml"));
      const std::string text((std::istreambuf_iterator<char>(qml)), std::istreambuf_iterator<char>());
      const auto at = text.find("classificationMax=\"");
      ASSERT_NE(at, std::string::npos) << series << t;
      EXPECT_NEAR(std::stod(text.substr(at + 19)), top, 1e-5 * top) << series << " " << t;
    }
  }
  // Nothing wet on the building's nodata cells.
  const Raster dmax = read(out_ / "max_depth.tif");
  for (std::size_t k = 0; k < dem.values.size(); ++k) {
    if (dem.values[k] == -9999.0f) {
      EXPECT_EQ(dmax.values[k], -9999.0f) << k;
    }
  }
  // forecast.nc: every variable on the DEM's grid and CRS, a band per output time, equal to the
  // GeoTIFF of that time.
  for (const auto& [variable, units] : std::vector<std::pair<std::string, std::string>>{
           {"depth", "m"}, {"speed", "m s-1"}, {"u", "m s-1"}, {"v", "m s-1"}, {"concentration", "kg m-3"}}) {
    const NetcdfVariable v = read_netcdf(out_ / "forecast.nc", variable);
    EXPECT_EQ(v.gt, dem.gt) << variable;
    EXPECT_EQ(v.epsg, "32613") << variable;
    EXPECT_EQ(v.units, units) << variable;
    EXPECT_EQ(v.nodata, -9999.0) << variable;
    EXPECT_EQ(v.times, (std::vector<double>{0.0, 20.0, 40.0})) << variable;
    if (variable == "u" || variable == "v") continue;
    for (std::size_t b = 0; b < v.bands.size(); ++b) {
      const Raster tif = read(out_ / (variable + "_t0000" + (b == 0 ? "00" : b == 1 ? "20" : "40") + ".tif"));
      EXPECT_EQ(v.bands[b], tif.values) << variable << " band " << b;
    }
  }
  {  // the velocity's magnitude is no more than the speed (the average of |v| >= |average of v|)
    const auto u = read_netcdf(out_ / "forecast.nc", "u"), v = read_netcdf(out_ / "forecast.nc", "v"),
               speed = read_netcdf(out_ / "forecast.nc", "speed");
    ASSERT_EQ(u.bands.size(), 3u);
    std::size_t moving = 0;
    for (std::size_t k = 0; k < u.bands[2].size(); ++k) {
      const float s = speed.bands[2][k];
      ASSERT_EQ(u.bands[2][k] == -9999.0f, s == -9999.0f) << k;
      if (s == -9999.0f) continue;
      EXPECT_LE(std::hypot(u.bands[2][k], v.bands[2][k]), s * (1.0f + 1e-5f) + 1e-6f) << k;
      moving += s > 0.01f;
    }
    EXPECT_GT(moving, 20u);
  }
  {  // gauges.gpkg: the gauge as a point in the DEM's CRS, its series in the related table
    GDALDataset* gpkg = static_cast<GDALDataset*>(GDALOpenEx((out_ / "gauges.gpkg").c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr));
    ASSERT_NE(gpkg, nullptr);
    OGRLayer* points = gpkg->GetLayerByName("gauges");
    OGRLayer* series = gpkg->GetLayerByName("gauge_series");
    ASSERT_NE(points, nullptr);
    ASSERT_NE(series, nullptr);
    EXPECT_STREQ(points->GetSpatialRef()->GetAuthorityCode(nullptr), "32613");
    EXPECT_EQ(series->GetGeomType(), wkbNone);
    ASSERT_EQ(points->GetFeatureCount(), 1);
    std::unique_ptr<OGRFeature> g(points->GetNextFeature());
    EXPECT_STREQ(g->GetFieldAsString("name"), "G1");
    const OGRPoint* p = g->GetGeometryRef()->toPoint();
    EXPECT_EQ(p->getX(), 500250.0);
    EXPECT_EQ(p->getY(), 4400100.0);
    EXPECT_TRUE(g->IsFieldSetAndNotNull(g->GetFieldIndex("max_level_m")));
    std::vector<double> times;
    for (auto& row : *series) {
      EXPECT_EQ(row->GetFieldAsInteger64("gauge_fid"), g->GetFID());
      EXPECT_STREQ(row->GetFieldAsString("gauge"), "G1");
      times.push_back(row->GetFieldAsDouble("time_s"));
      if (row->GetFieldAsInteger("wet")) EXPECT_GT(row->GetFieldAsDouble("depth_m"), 0.0);
      else EXPECT_FALSE(row->IsFieldSetAndNotNull(row->GetFieldIndex("concentration_kg_m3")));
    }
    EXPECT_EQ(times, (std::vector<double>{0.0, 20.0, 40.0}));
    GDALClose(gpkg);
  }
  const auto j = summary(out_);
  EXPECT_EQ(j["status"], "completed");
  EXPECT_LT(std::abs(j["pollutant_mass_kg"]["relative_residual"].get<double>()), 1e-10);
  EXPECT_LT(std::abs(j["water_mass_kg"]["relative_residual"].get<double>()), 1e-12);
  EXPECT_GT(j["pollutant_mass_kg"]["injected"].get<double>(), 0.0);
  EXPECT_LE(j["concentration_kg_m3"]["max"].get<double>(), 2.0);
  EXPECT_GE(j["concentration_kg_m3"]["min"].get<double>(), 0.0);
  // A closed domain: the summary states the energy-head bound and how near the run came to it
  // (below the allowance, or the run would have stopped with exit 3).
  EXPECT_EQ(j["numerics"]["pressure"], "blended");
  const auto& head = j["numerics"]["energy_head"];
  ASSERT_TRUE(head.contains("initial_head_m")) << j["numerics"].dump();
  EXPECT_GT(head["allowance_m"].get<double>(), 0.0);
  EXPECT_LT(head["largest_excess_m"].get<double>(), head["allowance_m"].get<double>());
  // Where the wall time went: every phase ran, and the phases account for the run's wall time.
  const auto& phases = j["wall_time_by_phase_s"];
  double sum = 0.0;
  for (const char* phase : {"setup", "solver", "observers", "outputs", "checkpoint", "other"}) {
    ASSERT_TRUE(phases.contains(phase)) << phase;
    EXPECT_GE(phases[phase].get<double>(), 0.0) << phase;
    sum += phases[phase].get<double>();
  }
  for (const char* phase : {"setup", "solver", "observers", "outputs"}) EXPECT_GT(phases[phase].get<double>(), 0.0) << phase;
  EXPECT_NEAR(sum, j["wall_time_s"].get<double>(), 1e-6 + 1e-3 * j["wall_time_s"].get<double>());
  double solver = 0.0;
  for (const char* phase : {"neighbours", "density", "forces", "transport", "bookkeeping"})
    solver += phases["solver_phases"][phase].get<double>();
  EXPECT_GT(phases["solver_phases"]["forces"].get<double>(), 0.0);
  EXPECT_LE(solver, 1.01 * phases["solver"].get<double>());
  EXPECT_GT(j["particle_steps"].get<double>(), j["steps"].get<double>());  // more than one particle per step
  EXPECT_NEAR(j["particle_steps_per_s"].get<double>(), j["particle_steps"].get<double>() / j["wall_time_s"].get<double>(),
              1e-9 * j["particle_steps_per_s"].get<double>());
  // The flood crossed the dam line: water downstream of x = 500150 m at the end.
  const Raster d = read(out_ / "depth_t000040.tif");
  std::size_t downstream = 0;
  for (int row = 0; row < d.height; ++row)
    for (int col = 32; col < d.width; ++col) downstream += d.values[row * d.width + col] != -9999.0f;
  EXPECT_GT(downstream, 20u);
}

TEST_F(Run, InterruptedAndResumedRunEqualsTheUninterruptedOne) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  const std::string receptors = " --receptor intake,500175,4400100 --receptor bank,500390,4400190";
  ASSERT_EQ(run(base() + receptors + " --out " + a.string()).code, 0);
  const Result stopped = run(base() + receptors + " --out " + b.string() + " --set run.interrupt_after_s=25");
  ASSERT_EQ(stopped.code, 130) << stopped.output;
  EXPECT_EQ(summary(b)["status"], "interrupted");
  EXPECT_TRUE(fs::exists(b / "checkpoint.h5"));
  EXPECT_FALSE(fs::exists(b / "concentration_t000040.tif"));
  EXPECT_FALSE(fs::exists(b / "forecast.nc"));  // under its temporary name until the run completes
  EXPECT_TRUE(fs::exists(b / ".forecast.nc.partial"));
  // What it computed is kept: the envelopes up to 25 s and a project that says so.
  EXPECT_TRUE(fs::exists(b / "max_depth.tif"));
  EXPECT_TRUE(fs::exists(b / "forecast.qgz"));
  const Raster early = read(b / "flood_arrival_time.tif");
  for (const float v : early.values) ASSERT_TRUE(v == -9999.0f || v <= 25.0f + 1.0f) << v;  // no arrival after the stop
  const Result resumed = run("--resume " + b.string() + " --quiet");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  EXPECT_EQ(summary(b)["status"], "completed");
  EXPECT_EQ(summary(a)["steps"], summary(b)["steps"]);
  // The first session's tallies came through the checkpoint by name: the particle-steps of
  // both sessions add up to the uninterrupted run's (whole counts, exact).
  EXPECT_EQ(summary(a)["particle_steps"].get<double>(), summary(b)["particle_steps"].get<double>());
  // The receptors' passages were in the checkpoint: the same receptors.json, byte for byte.
  const auto text_of = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_EQ(text_of(a / "receptors.json"), text_of(b / "receptors.json"));
  EXPECT_FALSE(text_of(a / "receptors.json").empty());
  for (const auto& e : fs::directory_iterator(a)) {
    if (e.path().extension() != ".tif") continue;
    const Raster ra = read(e.path()), rb = read(b / e.path().filename());
    ASSERT_EQ(ra.values.size(), rb.values.size()) << e.path().filename();
    for (std::size_t k = 0; k < ra.values.size(); ++k)
      ASSERT_EQ(ra.values[k], rb.values[k]) << e.path().filename() << " cell " << k;
  }
  // The interrupted session's forecast.nc was extended, not restarted: the same records.
  for (const char* variable : {"depth", "u", "concentration"}) {
    const NetcdfVariable va = read_netcdf(a / "forecast.nc", variable), vb = read_netcdf(b / "forecast.nc", variable);
    EXPECT_EQ(vb.times, (std::vector<double>{0.0, 20.0, 40.0})) << variable;
    EXPECT_EQ(va.times, vb.times) << variable;
    EXPECT_EQ(va.bands, vb.bands) << variable;
  }
}

// Receptors through the command line: the intake below the dam is reached (the dam break
// carries the reservoir's plume there), the one on the far bank is not; receptors.json and .csv
// agree, the console lists them, summary.json holds the list; the hazard envelopes carry the
// DEM's grid and nodata where never wet, and the classes are 1 ... 6.
TEST_F(Run, ReceptorsReportTheirPassageAndHazardEnvelopesAreWritten) {
  // Not --quiet: the console lines are information.
  std::string args = base();
  args.erase(args.find(" --quiet"), 8);
  const Result r = run(args + " --receptor intake,500175,4400100 --receptor bank,500390,4400190,0.5 --out " +
                       out_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream in(out_ / "receptors.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j["receptors"].size(), 2u);
  const auto& intake = j["receptors"][0]["species"]["pollutant"];
  EXPECT_EQ(j["receptors"][0]["name"], "intake");
  EXPECT_EQ(j["receptors"][0]["shape"], "point");
  // The default threshold is the arrival threshold: 1 % of the source's C0 = 2 kg/m^3.
  EXPECT_DOUBLE_EQ(intake["threshold_kg_m3"].get<double>(), 0.02);
  ASSERT_TRUE(intake["reached"].get<bool>()) << j.dump(2);
  const double up = intake["first_above_s"].get<double>(), peak_t = intake["peak_time_s"].get<double>();
  EXPECT_GT(up, 0.0);
  EXPECT_LE(up, peak_t);
  EXPECT_GE(intake["peak_kg_m3"].get<double>(), 0.02);
  EXPECT_LE(intake["peak_kg_m3"].get<double>(), 2.0);
  EXPECT_GT(intake["dose_kg_s_m3"].get<double>(), 0.0);
  if (intake["above_at_end"].get<bool>())
    EXPECT_NEAR(intake["duration_above_s"].get<double>(), 40.0 - up, 40.0 - up);
  else
    EXPECT_GT(intake["back_below_s"].get<double>(), up);
  const auto& bank = j["receptors"][1]["species"]["pollutant"];
  EXPECT_FALSE(bank["reached"].get<bool>());
  EXPECT_TRUE(bank["first_above_s"].is_null());
  EXPECT_TRUE(bank["back_below_s"].is_null());
  EXPECT_EQ(bank["duration_above_s"].get<double>(), 0.0);
  EXPECT_EQ(bank["threshold_kg_m3"].get<double>(), 0.5);
  EXPECT_EQ(summary(out_)["receptors"], j["receptors"]);
  {  // receptors.gpkg: the points in the DEM's CRS, their results in the related table
    GDALDataset* gpkg = static_cast<GDALDataset*>(
        GDALOpenEx((out_ / "receptors.gpkg").c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr));
    ASSERT_NE(gpkg, nullptr);
    OGRLayer* points = gpkg->GetLayerByName("receptors");
    OGRLayer* results = gpkg->GetLayerByName("receptor_results");
    ASSERT_NE(points, nullptr);
    ASSERT_NE(results, nullptr);
    EXPECT_EQ(results->GetGeomType(), wkbNone);
    ASSERT_EQ(points->GetFeatureCount(), 2);
    std::unique_ptr<OGRFeature> first(points->GetNextFeature());
    EXPECT_STREQ(first->GetFieldAsString("name"), "intake");
    EXPECT_EQ(first->GetFieldAsInteger("reached"), 1);
    EXPECT_FALSE(first->IsFieldSetAndNotNull(first->GetFieldIndex("area_m2")));  // a point
    EXPECT_EQ(first->GetGeometryRef()->toPoint()->getX(), 500175.0);
    EXPECT_EQ(first->GetGeometryRef()->toPoint()->getY(), 4400100.0);
    std::vector<std::string> rows;
    for (auto& row : *results) {
      rows.push_back(row->GetFieldAsString("receptor"));
      EXPECT_STREQ(row->GetFieldAsString("species"), "pollutant");
      const bool reached = row->GetFieldAsInteger("reached") != 0;
      EXPECT_EQ(reached, rows.back() == "intake");
      // Times never reached are NULL; the intake's first time above is receptors.json's.
      EXPECT_EQ(row->IsFieldSetAndNotNull(row->GetFieldIndex("first_above_s")), reached);
      if (reached) {
        EXPECT_EQ(row->GetFieldAsDouble("first_above_s"), up);
      }
    }
    EXPECT_EQ(rows, (std::vector<std::string>{"intake", "bank"}));
    GDALClose(gpkg);
  }
  // The CSV: a header and a row per receptor, the never-reached one with empty times.
  std::ifstream csv(out_ / "receptors.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(csv, line);)
    if (!line.empty() && line[0] != '#') rows.push_back(line);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].rfind("receptor,species,shape,threshold_kg_m3,reached,first_above_s", 0), 0u);
  EXPECT_EQ(rows[1].rfind("intake,pollutant,point,0.02,true,", 0), 0u) << rows[1];
  EXPECT_EQ(rows[2].rfind("bank,pollutant,point,0.5,false,,", 0), 0u) << rows[2];
  // The console's last lines name both.
  EXPECT_NE(r.output.find("receptor 'intake' (pollutant >= 0.02 kg m-3): above from t = "), std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("receptor 'bank' (pollutant >= 0.5 kg m-3): not reached"), std::string::npos) << r.output;
  // The record reruns the case: the flags became [[receptor]] tables.
  std::ifstream resolved(out_ / "resolved_scene.toml");
  const std::string text((std::istreambuf_iterator<char>(resolved)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("[[receptor]]\nname = 'intake'\nx = 500175.0\ny = 4400100.0\nthreshold_kg_m3 = 0.02"),
            std::string::npos);

  // Hazard: on the DEM grid, nodata where max_depth is, classes 1 ... 6, d v <= max depth x max
  // speed of the envelopes (the class and d v are of states seen together).
  for (const char* name : {"max_depth_velocity.tif", "hazard_class.tif", "max_depth_velocity.qml", "hazard_class.qml",
                           "max_depth_velocity.png", "hazard_class.png"})
    EXPECT_TRUE(fs::exists(out_ / name)) << name;
  const Raster dv = read(out_ / "max_depth_velocity.tif"), cls = read(out_ / "hazard_class.tif"),
               depth = read(out_ / "max_depth.tif"), dem = read(dir_ / "dem.tif");
  ASSERT_EQ(dv.values.size(), dem.values.size());
  ASSERT_EQ(cls.values.size(), dem.values.size());
  EXPECT_EQ(dv.gt, dem.gt);
  EXPECT_EQ(cls.gt, dem.gt);
  EXPECT_EQ(cls.epsg, dem.epsg);
  EXPECT_EQ(cls.nodata, 0.0);
  int classes[7] = {};
  for (std::size_t k = 0; k < dv.values.size(); ++k) {
    const bool wet = depth.values[k] != static_cast<float>(depth.nodata);
    EXPECT_EQ(dv.values[k] != static_cast<float>(dv.nodata), wet) << k;
    EXPECT_EQ(cls.values[k] != 0.0f, wet) << k;
    if (!wet) continue;
    EXPECT_GE(dv.values[k], 0.0f);
    ASSERT_GE(cls.values[k], 1.0f);
    ASSERT_LE(cls.values[k], 6.0f);
    ++classes[static_cast<int>(cls.values[k])];
  }
  std::printf("[ measured ] hazard cells H1..H6: %d %d %d %d %d %d\n", classes[1], classes[2], classes[3], classes[4],
              classes[5], classes[6]);
  EXPECT_GT(classes[1] + classes[2] + classes[3] + classes[4] + classes[5] + classes[6], 0);
  std::ifstream qml(out_ / "hazard_class.qml");
  const std::string style((std::istreambuf_iterator<char>(qml)), std::istreambuf_iterator<char>());
  EXPECT_NE(style.find("type=\"paletted\""), std::string::npos);
  EXPECT_NE(style.find("value=\"6\""), std::string::npos);
}

TEST_F(Run, BadReceptorsStopBeforeAnythingIsWritten) {
  for (const auto& [flag, expect] : std::vector<std::pair<std::string, std::string>>{
           {"--receptor intake,500250", "--receptor"},
           {"--receptor intake,400000,4400100", "outside the DEM"},
           {"--receptor intake,500310,4400100", "nodata"},
           {"--receptor a,500250,4400100 --receptor a,500260,4400100", "named 'a'"},
           {"--set hazard.h3_depth_m=0.4", "hazard.h3_depth_m"}}) {
    const Result r = run(base() + " " + flag + " --out " + out_.string());
    EXPECT_EQ(r.code, 2) << flag << "\n" << r.output;
    EXPECT_NE(r.output.find(expect), std::string::npos) << flag << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out_)) << flag;
  }
}

// Outputs 0.25 s apart: every output time has its own files (the tag keeps milliseconds), and
// the consumers of the names (styles, snapshots, quick looks) follow the same tag.
TEST_F(Run, OutputsAQuarterSecondApartAllHaveTheirOwnFiles) {
  const Result r = run(base("1", "0.25") + " --out " + out_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::set<std::string> depth_files;
  for (const char* t : {"t000000.000", "t000000.250", "t000000.500", "t000000.750", "t000001.000"}) {
    for (const std::string stem : {"depth_", "speed_", "concentration_"}) {
      EXPECT_TRUE(fs::exists(out_ / (stem + t + ".tif"))) << stem << t;
      EXPECT_TRUE(fs::exists(out_ / (stem + t + ".qml"))) << stem << t;
    }
    for (const std::string& name : {std::string("particles_") + t + ".h5", std::string("particles_") + t + ".xdmf",
                                   std::string("concentration_") + t + ".png"})
      EXPECT_TRUE(fs::exists(out_ / name)) << name;
    depth_files.insert((out_ / (std::string("depth_") + t + ".tif")).string());
  }
  std::size_t tifs = 0;
  for (const auto& e : fs::directory_iterator(out_))
    tifs += e.path().filename().string().starts_with("depth_t") && e.path().extension() == ".tif";
  EXPECT_EQ(tifs, 5u);
  // Distinct contents too: the water moved between the first and the last output.
  const Raster first = read(out_ / "depth_t000000.000.tif"), last = read(out_ / "depth_t000001.000.tif");
  ASSERT_EQ(first.values.size(), last.values.size());
  EXPECT_NE(first.values, last.values);
  EXPECT_EQ(depth_files.size(), 5u);
  EXPECT_EQ(read_netcdf(out_ / "forecast.nc", "depth").times, (std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}));
}

TEST_F(Run, NetcdfCanBeTurnedOff) {
  const Result r = run(base("20", "10") + " --set output.netcdf=false --out " + out_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out_ / "depth_t000020.tif"));
  EXPECT_FALSE(fs::exists(out_ / "forecast.nc"));
  EXPECT_FALSE(fs::exists(out_ / ".forecast.nc.partial"));
}

TEST_F(Run, QgisProjectCanBeTurnedOff) {
  const Result r = run(base("20", "10") + " --set output.qgis_project=false --out " + out_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  EXPECT_TRUE(fs::exists(out_ / "depth_t000020.tif"));
  EXPECT_FALSE(fs::exists(out_ / "forecast.qgz"));
  EXPECT_FALSE(fs::exists(out_ / "dem.tif"));
}

TEST_F(Run, StartTimeIsRecordedAndABadOneNamed) {
  // None given: the run's own start, recorded for --resume and reruns.
  Result r = run(base("20", "10") + " --out " + out_.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto recorded = summary(out_)["scene"]["run.start_time"];
  EXPECT_EQ(recorded["value"].get<std::string>().size(), 20u) << recorded;  // 2026-12-25T14:30:00Z
  EXPECT_EQ(recorded["from"], "the time the run started") << recorded;
  r = run(base("20", "10") + " --set run.start_time=25.12.2026 --out " + (dir_ / "bad").string());
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("run.start_time = \"25.12.2026\""), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(Run, BadInputsStopBeforeAnythingIsWritten) {
  const std::string dem = " --dem " + (dir_ / "dem.tif").string();
  const std::string water = " --water-level 100.5 --water-seed 500100,4400100";
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases{
      {dem + water + " --source 400000,4400100,20", "outside"},
      {dem + water + " --source 500310,4400100,5", "nodata"},
      {dem + " --water-level 90 --water-seed 500100,4400100 --source 500120,4400100,20", "level"},
      {dem + water + " --dam 500150,4300000,500150,4400200 --source 500120,4400100,20", "dam"},
      {dem + water + " --source 500120,4400100,0", "radius"},
      {dem + water + " --source 500120,4400100,-5", "radius"},
      {dem + water + " --source '500120;4400100'", "--source"},
      {dem + water + " --source 500120,4400100,20 --gauge G1,500250", "gauge"},
      {dem + water + " --source 500120,4400100,20 --diffusion sometimes", "--diffusion"},
      {water + " --source 500120,4400100,20", "DEM"},
  };
  for (const auto& c : cases) {
    const Result r = run(c.args + " --out " + out_.string());
    EXPECT_EQ(r.code, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.expect), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out_)) << c.args;
  }
  // An output folder under a file cannot be created.
  std::ofstream(dir_ / "a_file") << "x";
  const Result r = run(base() + " --out " + (dir_ / "a_file" / "out").string());
  EXPECT_EQ(r.code, 2) << r.output;
}

TEST_F(Run, RefusesToOverwriteARunUnlessAsked) {
  ASSERT_EQ(run(base("4", "2") + " --out " + out_.string()).code, 0);
  const auto before = fs::last_write_time(out_ / "summary.json");
  const Result again = run(base("4", "2") + " --out " + out_.string());
  EXPECT_EQ(again.code, 2);
  EXPECT_NE(again.output.find("--overwrite"), std::string::npos) << again.output;
  EXPECT_EQ(fs::last_write_time(out_ / "summary.json"), before);
  EXPECT_EQ(run(base("4", "2") + " --overwrite --out " + out_.string()).code, 0);
}

}  // namespace
