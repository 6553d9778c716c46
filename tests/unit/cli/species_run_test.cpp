// `sphflood run` with [[pollutant]] tables: a decaying spill forming a product, each species with
// its own files (name in file and band), ledger and receptor thresholds, and an interrupted and
// resumed run equal to the uninterrupted one.
#include <gdal_priv.h>
#include <ogrsf_frmts.h>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "support/cli_runner.hpp"
#include "support/raster_files.hpp"
#include "support/raster_readback.hpp"
#include "support/temp_dirs.hpp"
#include "support/valley_scene.hpp"

namespace {

namespace fs = std::filesystem;
using namespace sphflood::testing;

using Result = CliResult;
Result run(const std::string& args) { return run_cli(args); }

std::string band_description(const fs::path& tif) {
  GDALAllRegister();
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(tif.c_str(), GA_ReadOnly));
  if (!ds) return "";
  const std::string d = ds->GetRasterBand(1)->GetDescription();
  GDALClose(ds);
  return d;
}

// The valley of support/valley_scene.hpp (5 m cells falling east, a reservoir behind a dam at
// x = 500150 m) with a spill of half-life 20 s forming "product" (yield 0.5, conservative), and a
// second, continuous source of product in the reservoir.
class SpeciesRun : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fresh_test_dir("species_");
    write_valley_dem(dir_);
    std::ofstream(dir_ / "scene.toml") << R"(
[[pollutant]]
name = "spill"
half_life_s = 20.0
daughter = "product"
yield = 0.5

[[pollutant]]
name = "product"

[[source]]
name = "tank"
x = 500120.0
y = 4400100.0
radius = 20.0
c0 = 2.0

[[source]]
name = "drain"
pollutant = "product"
x = 500080.0
y = 4400100.0
radius = 10.0
rate = 0.05
start = 5.0
end = 15.0

[[receptor]]
name = "intake"
x = 500175.0
y = 4400100.0
thresholds = {product = 0.005}
)";
  }
  std::string args(const fs::path& out) const {
    return "--scene " + (dir_ / "scene.toml").string() + " --dem " + (dir_ / "dem.tif").string() +
           kValleyReservoirFlags + " --duration 40 --output-every 20 --gauge G1,500250,4400100 --quiet --out " + out.string();
  }
  fs::path dir_;
};

TEST_F(SpeciesRun, EachSpeciesHasItsFilesLedgerAndReceptorPassage) {
  const fs::path out = dir_ / "out";
  const Result r = run(args(out));
  ASSERT_EQ(r.code, 0) << r.output;
  // The first species keeps the file names of a one-pollutant run, its name in the bands; the
  // second has its own files.
  EXPECT_EQ(band_description(out / "max_concentration.tif"), "maximum spill concentration");
  EXPECT_EQ(band_description(out / "concentration_t000040.tif"), "spill concentration");
  for (const char* name : {"max_concentration_product.tif", "time_of_max_concentration_product.tif",
                           "arrival_time_product.tif", "concentration_product_t000000.tif",
                           "concentration_product_t000040.tif", "concentration_product_t000040.png",
                           "max_concentration_product.png"})
    EXPECT_TRUE(fs::exists(out / name)) << name;
  EXPECT_EQ(band_description(out / "max_concentration_product.tif"), "maximum product concentration");
  EXPECT_EQ(band_description(out / "concentration_product_t000040.tif"), "product concentration");
  const auto product = sphflood::testing::read_raster(out / "max_concentration_product.tif");
  float top = 0.0f;
  for (const float v : product.values)
    if (v != static_cast<float>(product.nodata)) top = std::max(top, v);
  EXPECT_GT(top, 0.0f);
  {  // forecast.nc holds the product as concentration_product, a band per output equal to its GeoTIFF
    const std::string name = "NETCDF:\"" + (out / "forecast.nc").string() + "\":concentration_product";
    GDALDataset* nc = static_cast<GDALDataset*>(GDALOpen(name.c_str(), GA_ReadOnly));
    ASSERT_NE(nc, nullptr);
    ASSERT_EQ(nc->GetRasterCount(), 3);  // t = 0, 20, 40 s
    const auto tif = sphflood::testing::read_raster(out / "concentration_product_t000040.tif");
    std::vector<float> band(tif.values.size());
    ASSERT_EQ(nc->GetRasterBand(3)->RasterIO(GF_Read, 0, 0, nc->GetRasterXSize(), nc->GetRasterYSize(), band.data(),
                                             nc->GetRasterXSize(), nc->GetRasterYSize(), GDT_Float32, 0, 0),
              CE_None);
    EXPECT_EQ(band, tif.values);
    EXPECT_STREQ(nc->GetRasterBand(3)->GetMetadataItem("units"), "kg m-3");
    GDALClose(nc);
  }

  // summary.json: per species, a ledger that closes with the decayed and produced mass.
  const auto j = sphflood::testing::read_summary(out);
  ASSERT_EQ(j["species"].size(), 2u) << j.dump(2);
  const auto& spill = j["species"][0]["mass_kg"];
  const auto& made = j["species"][1]["mass_kg"];
  EXPECT_EQ(j["species"][0]["daughter"], "product");
  EXPECT_NEAR(j["species"][0]["decay_rate_s"].get<double>(), std::log(2.0) / 20.0, 1e-15);
  EXPECT_GT(spill["decayed_kg"].get<double>(), 0.0);
  EXPECT_GT(made["produced_kg"].get<double>(), 0.0);
  EXPECT_NEAR(made["injected"].get<double>(), 0.05 * 10.0, 1e-12);  // the drain's 0.05 kg/s for 10 s
  EXPECT_LT(std::abs(spill["relative_residual"].get<double>()), 1e-12);
  EXPECT_LT(std::abs(made["relative_residual"].get<double>()), 1e-12);
  // Two half-lives: the spill has lost about three quarters, of which half became product.
  EXPECT_NEAR(spill["decayed_kg"].get<double>() / spill["injected"].get<double>(), 0.75, 0.01);

  // gauges.csv: a column per further species, in the series and in the summary.
  std::ifstream csv(out / "gauges.csv");
  std::string header, line, summary_header;
  while (std::getline(csv, line)) {
    if (line.rfind("time_s,", 0) == 0) header = line;
    if (line.rfind("gauge,", 0) == 0) summary_header = line;
  }
  EXPECT_EQ(header, "time_s,gauge,x,y,depth_m,speed_m_s,concentration_kg_m3,concentration_product_kg_m3");
  EXPECT_NE(summary_header.find(",max_concentration_product_kg_m3"), std::string::npos) << summary_header;
  {  // gauges.gpkg: the same columns, a wet row with the product's C, the maximum on the point
    GDALDataset* gpkg = static_cast<GDALDataset*>(
        GDALOpenEx((out / "gauges.gpkg").c_str(), GDAL_OF_VECTOR, nullptr, nullptr, nullptr));
    ASSERT_NE(gpkg, nullptr);
    OGRLayer* points = gpkg->GetLayerByName("gauges");
    OGRLayer* series = gpkg->GetLayerByName("gauge_series");
    ASSERT_NE(points, nullptr);
    ASSERT_NE(series, nullptr);
    ASSERT_GE(series->GetLayerDefn()->GetFieldIndex("concentration_product_kg_m3"), 0);
    std::unique_ptr<OGRFeature> g(points->GetNextFeature());
    ASSERT_GE(g->GetFieldIndex("max_concentration_product_kg_m3"), 0);
    double largest = 0.0;
    for (auto& row : *series)
      if (row->GetFieldAsInteger("wet"))
        largest = std::max(largest, row->GetFieldAsDouble("concentration_product_kg_m3"));
    EXPECT_GT(largest, 0.0);
    EXPECT_GE(g->GetFieldAsDouble("max_concentration_product_kg_m3"), largest);
    GDALClose(gpkg);
  }

  // receptors.json: the intake per species, the product with its own threshold.
  std::ifstream in(out / "receptors.json");
  const auto rj = nlohmann::json::parse(in);
  const auto& species = rj["receptors"][0]["species"];
  ASSERT_TRUE(species.contains("spill") && species.contains("product")) << rj.dump(2);
  EXPECT_EQ(species["product"]["threshold_kg_m3"].get<double>(), 0.005);
  EXPECT_EQ(species["spill"]["threshold_kg_m3"].get<double>(), 0.02);  // the arrival threshold, 1 % of C0
  EXPECT_TRUE(species["spill"]["reached"].get<bool>());
}

TEST_F(SpeciesRun, InterruptedAndResumedRunEqualsTheUninterruptedOne) {
  const fs::path a = dir_ / "a", b = dir_ / "b";
  ASSERT_EQ(run(args(a)).code, 0);
  const Result stopped = run(args(b) + " --set run.interrupt_after_s=25");
  ASSERT_EQ(stopped.code, 130) << stopped.output;
  const Result resumed = run("--resume " + b.string() + " --quiet");
  ASSERT_EQ(resumed.code, 0) << resumed.output;
  const auto ja = sphflood::testing::read_summary(a), jb = sphflood::testing::read_summary(b);
  EXPECT_EQ(ja["species"], jb["species"]);
  for (const auto& e : fs::directory_iterator(a)) {
    if (e.path().extension() != ".tif") continue;
    const auto ra = sphflood::testing::read_raster(e.path()), rb = sphflood::testing::read_raster(b / e.path().filename());
    ASSERT_EQ(ra.values, rb.values) << e.path().filename();
  }
  std::ifstream ia(a / "receptors.json"), ib(b / "receptors.json");
  EXPECT_EQ(nlohmann::json::parse(ia), nlohmann::json::parse(ib));
  // The gauges' species columns were in the checkpoint too: the same gauges.csv, byte for byte.
  const auto text_of = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  EXPECT_NE(text_of(a / "gauges.csv").find("concentration_product_kg_m3"), std::string::npos);
  EXPECT_EQ(text_of(a / "gauges.csv"), text_of(b / "gauges.csv"));
}

TEST_F(SpeciesRun, BadSpeciesInputStopsBeforeAnythingIsWritten) {
  std::ofstream(dir_ / "bad.toml") << "[[pollutant]]\nname = \"a\"\n[[source]]\nx = 500120.0\ny = 4400100.0\n"
                                      "radius = 20.0\npollutant = \"b\"\n";
  const fs::path out = dir_ / "bad";
  std::string a = args(out);
  a.replace(a.find((dir_ / "scene.toml").string()), (dir_ / "scene.toml").string().size(), (dir_ / "bad.toml").string());
  const Result r = run(a);
  EXPECT_EQ(r.code, 2) << r.output;
  EXPECT_NE(r.output.find("pollutant = \"b\" is no [[pollutant]] of the scene (they are: a)"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The river reach of run_test.cpp (600 m of 10 m cells, an inflow of 50 m^3/s with C = 1 on the
// west edge, an outflow at the normal depth on the east edge), its tracer decaying (half-life
// 300 s) into a stable product: the inflow brings the first species, the outflow carries both
// away (the front, at about 0.8 m/s, reaches the outlet after some 750 s), and both ledgers close
// with their boundary terms.
TEST(SpeciesRiver, OpenBoundariesCarryEverySpeciesWithClosedLedgers) {
  const fs::path dir = fresh_dir("species_river");
  RasterSpec spec;
  spec.width = 60;
  spec.height = 14;
  spec.gt = {500000.0, 10.0, 0.0, 4400140.0, 0.0, -10.0};
  spec.has_nodata = true;
  const auto bank = [](int r) { return r < 2 || r >= 12; };
  write_raster(dir / "dem.tif", spec, [&](int c, int r) { return bank(r) ? -9999.0 : 100.0 - 0.001 * (c + 0.5) * 10.0; });
  write_raster(dir / "depth.tif", spec, [&](int, int r) { return bank(r) ? 0.0 : 0.639230; });
  std::ofstream(dir / "scene.toml") << "[[pollutant]]\nname = \"tracer\"\nhalf_life_s = 300.0\ndaughter = \"product\"\n"
                                       "[[pollutant]]\nname = \"product\"\n";
  const fs::path out = dir / "out";
  const Result r = run("--scene " + (dir / "scene.toml").string() + " --dem " + (dir / "dem.tif").string() +
                       " --initial-depth " + (dir / "depth.tif").string() +
                       " --roughness 0.03 --diffusion none --inflow 500000,4400020,500000,4400120,50,1"
                       " --outflow 500600,4400120,500600,4400020,0.63923 --duration 1000 --output-every 500 --quiet"
                       " --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  const auto j = sphflood::testing::read_summary(out);
  const auto& tracer = j["species"][0]["mass_kg"];
  const auto& product = j["species"][1]["mass_kg"];
  EXPECT_GT(tracer["boundary_in"].get<double>(), 0.0);
  EXPECT_GT(tracer["boundary_out"].get<double>(), 0.0);
  EXPECT_GT(product["boundary_out"].get<double>(), 0.0);
  EXPECT_EQ(product["boundary_in"].get<double>(), 0.0);
  // The one-species river test's bound (its measured residual is at round-off).
  EXPECT_LT(std::abs(tracer["relative_residual"].get<double>()), 1e-10);
  EXPECT_LT(std::abs(product["relative_residual"].get<double>()), 1e-10);
  std::printf("[ measured ] species river: tracer in %.1f out %.1f decayed %.1f kg, residual %.1e; product out %.1f "
              "kg, residual %.1e\n",
              tracer["boundary_in"].get<double>(), tracer["boundary_out"].get<double>(),
              tracer["decayed_kg"].get<double>(), tracer["relative_residual"].get<double>(),
              product["boundary_out"].get<double>(), product["relative_residual"].get<double>());
}

}  // namespace
