// Particle snapshots: HDF5 values in map coordinates, z from bed + depth, XDMF references, atomicity.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

#include "sphflood/core/error.hpp"
#include "sphflood/io/particle_snapshot.hpp"
#include "support/temp_dirs.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::fresh_dir;
namespace fs = std::filesystem;

std::vector<double> read_dataset(const fs::path& h5, const std::string& name) {
  const hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(file, 0);
  const hid_t ds = H5Dopen2(file, name.c_str(), H5P_DEFAULT);
  EXPECT_GE(ds, 0) << name;
  const hid_t space = H5Dget_space(ds);
  EXPECT_EQ(H5Sget_simple_extent_ndims(space), 1);
  hsize_t n = 0;
  H5Sget_simple_extent_dims(space, &n, nullptr);
  std::vector<double> values(n);
  if (n > 0) {
    EXPECT_GE(H5Dread(ds, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), 0);
  }
  H5Sclose(space);
  H5Dclose(ds);
  H5Fclose(file);
  return values;
}

std::string read_units(const fs::path& h5, const std::string& name) {
  const hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t attr = H5Aopen_by_name(file, name.c_str(), "units", H5P_DEFAULT, H5P_DEFAULT);
  const hid_t type = H5Aget_type(attr);
  char* text = nullptr;
  H5Aread(attr, type, &text);
  std::string value = text ? text : "";
  H5free_memory(text);
  H5Tclose(type);
  H5Aclose(attr);
  H5Fclose(file);
  return value;
}

double read_time(const fs::path& h5) {
  const hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  const hid_t attr = H5Aopen(file, "time", H5P_DEFAULT);
  double t = -1.0;
  H5Aread(attr, H5T_NATIVE_DOUBLE, &t);
  H5Aclose(attr);
  H5Fclose(file);
  return t;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct Particles {
  std::vector<double> x, y, bed, depth, u, c;
  explicit Particles(std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) {
      x.push_back(0.5 + 1.25 * i);
      y.push_back(100.0 - 0.75 * i);
      bed.push_back(2770.0 + 0.01 * i);
      depth.push_back(0.1 * (i % 7));
      u.push_back(-0.3 + 0.02 * i);
      c.push_back(i % 3 == 0 ? 0.0 : 1e-3 * i);
    }
  }
};

io::ParticleSnapshot snapshot_of(const Particles& p, double time) {
  io::ParticleSnapshot s;
  s.time = time;
  s.origin = Vec2(500000.0, 4400000.0);  // a UTM-like origin: large northing
  s.x = p.x;
  s.y = p.y;
  s.bed = p.bed;
  s.depth = p.depth;
  s.fields = {{"depth", "m", p.depth}, {"u", "m s-1", p.u}, {"concentration", "kg m-3", p.c}};
  return s;
}

TEST(ParticleSnapshot, WritesMapCoordinatesSurfaceElevationAndFields) {
  const auto dir = fresh_dir("snapshot_values");
  const Particles p(37);
  const auto h5 = dir / "particles_t000600.h5";
  io::write_particle_snapshot(h5, snapshot_of(p, 600.0));

  const auto x = read_dataset(h5, "x"), y = read_dataset(h5, "y"), z = read_dataset(h5, "z");
  ASSERT_EQ(x.size(), 37u);
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i], p.x[i] + 500000.0);  // exactly the sum, no other rounding
    EXPECT_EQ(y[i], p.y[i] + 4400000.0);
    EXPECT_EQ(z[i], p.bed[i] + p.depth[i]);
  }
  EXPECT_EQ(read_dataset(h5, "depth"), p.depth);
  EXPECT_EQ(read_dataset(h5, "u"), p.u);
  EXPECT_EQ(read_dataset(h5, "concentration"), p.c);
  EXPECT_EQ(read_units(h5, "u"), "m s-1");
  EXPECT_EQ(read_units(h5, "concentration"), "kg m-3");
  EXPECT_EQ(read_units(h5, "x"), "m");
  EXPECT_EQ(read_time(h5), 600.0);

  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"particles_t000600.h5", "particles_t000600.xdmf"}));
}

TEST(ParticleSnapshot, ZIsZeroWithoutBedAndDepth) {
  const auto dir = fresh_dir("snapshot_flat");
  const Particles p(5);
  io::ParticleSnapshot s;
  s.x = p.x;
  s.y = p.y;
  io::write_particle_snapshot(dir / "p.h5", s);
  EXPECT_EQ(read_dataset(dir / "p.h5", "z"), std::vector<double>(5, 0.0));
  EXPECT_EQ(read_dataset(dir / "p.h5", "x"), p.x);  // origin (0, 0)
}

TEST(ParticleSnapshot, XdmfDescribesPolyvertexGridAndReferencesEveryDataset) {
  const auto dir = fresh_dir("snapshot_xdmf");
  const Particles p(37);
  const auto h5 = dir / "particles_t000600.h5";
  io::write_particle_snapshot(h5, snapshot_of(p, 600.5));
  EXPECT_EQ(io::xdmf_path_for(h5), dir / "particles_t000600.xdmf");
  const std::string xml = read_text(dir / "particles_t000600.xdmf");

  EXPECT_NE(xml.find("<Xdmf Version=\"3.0\">"), std::string::npos);
  EXPECT_NE(xml.find("<Time Value=\"600.5\"/>"), std::string::npos);
  EXPECT_NE(xml.find("TopologyType=\"Polyvertex\" NumberOfElements=\"37\" NodesPerElement=\"1\""),
            std::string::npos);
  EXPECT_NE(xml.find("GeometryType=\"X_Y_Z\""), std::string::npos);
  EXPECT_NE(xml.find("<DataItem Dimensions=\"37 1\" NumberType=\"Int\" Precision=\"8\" Format=\"HDF\">"
                     "particles_t000600.h5:/connectivity</DataItem>"),
            std::string::npos);
  // Every DataItem: 37 float64 values from a dataset of the .h5, referred to by file name only.
  const std::regex item(
      R"re(<DataItem Dimensions="(\d+)" NumberType="Float" Precision="8" Format="HDF">([^<]*)</DataItem>)re");
  std::vector<std::string> references;
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), item); it != std::sregex_iterator(); ++it) {
    EXPECT_EQ((*it)[1].str(), "37");
    references.push_back((*it)[2].str());
  }
  EXPECT_EQ(references, (std::vector<std::string>{
                            "particles_t000600.h5:/x", "particles_t000600.h5:/y",
                            "particles_t000600.h5:/z", "particles_t000600.h5:/depth",
                            "particles_t000600.h5:/u", "particles_t000600.h5:/concentration"}));
  for (const std::string& ref : references) {  // each reference resolves to 37 values
    const std::string dataset = ref.substr(ref.find(":/") + 2);
    EXPECT_EQ(read_dataset(h5, dataset).size(), 37u) << dataset;
  }
  {  // connectivity: one vertex per particle, in order
    const hid_t file = H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t ds = H5Dopen2(file, "connectivity", H5P_DEFAULT);
    const hid_t space = H5Dget_space(ds);
    hsize_t dims[2] = {0, 0};
    EXPECT_EQ(H5Sget_simple_extent_dims(space, dims, nullptr), 2);
    EXPECT_EQ(dims[0], 37u);
    EXPECT_EQ(dims[1], 1u);
    std::vector<std::int64_t> ids(37, -1);
    EXPECT_GE(H5Dread(ds, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, ids.data()), 0);
    for (std::size_t i = 0; i < ids.size(); ++i) EXPECT_EQ(ids[i], static_cast<std::int64_t>(i));
    H5Sclose(space);
    H5Dclose(ds);
    H5Fclose(file);
  }
  for (const char* name : {"depth", "u", "concentration"})
    EXPECT_NE(xml.find(std::string("<Attribute Name=\"") + name +
                       "\" AttributeType=\"Scalar\" Center=\"Node\">"),
              std::string::npos)
        << name;
  EXPECT_NE(xml.find("<Information Name=\"units\" Value=\"kg m-3\"/>"), std::string::npos);
  // Balanced elements: a cheap well-formedness check without an XML parser.
  const auto count = [&](const std::string& s) {
    std::size_t k = 0;
    for (std::size_t pos = xml.find(s); pos != std::string::npos; pos = xml.find(s, pos + 1)) ++k;
    return k;
  };
  EXPECT_EQ(count("<Attribute "), count("</Attribute>"));
  EXPECT_EQ(count("<DataItem "), count("</DataItem>"));
  EXPECT_EQ(count("<Grid "), count("</Grid>"));
}

TEST(ParticleSnapshot, EmptySnapshotAndOverwrite) {
  const auto dir = fresh_dir("snapshot_empty");
  const auto h5 = dir / "p.h5";
  const Particles p(10);
  io::write_particle_snapshot(h5, snapshot_of(p, 1.0));
  io::ParticleSnapshot none;  // every particle has left the domain
  none.fields = {{"depth", "m", {}}};
  io::write_particle_snapshot(h5, none);
  EXPECT_TRUE(read_dataset(h5, "x").empty());
  EXPECT_TRUE(read_dataset(h5, "depth").empty());
  const std::string xml = read_text(dir / "p.xdmf");
  EXPECT_NE(xml.find("NumberOfElements=\"0\""), std::string::npos);
  // Not X_Y_Z: the Xdmf3 library fails on three empty arrays (see particle_snapshot.cpp).
  EXPECT_NE(xml.find("<Geometry GeometryType=\"XYZ\">"), std::string::npos);
  EXPECT_NE(xml.find("Dimensions=\"0 3\""), std::string::npos);
}

TEST(ParticleSnapshot, InconsistentInputIsRefusedBeforeWriting) {
  const auto dir = fresh_dir("snapshot_bad");
  const Particles p(10);
  const std::vector<double> short_field(9, 1.0);
  io::ParticleSnapshot s = snapshot_of(p, 0.0);
  s.fields.push_back({"short", "1", short_field});
  EXPECT_THROW(io::write_particle_snapshot(dir / "a.h5", s), Error);
  s = snapshot_of(p, 0.0);
  s.fields.push_back({"u", "m s-1", p.u});  // repeated
  EXPECT_THROW(io::write_particle_snapshot(dir / "a.h5", s), Error);
  s = snapshot_of(p, 0.0);
  s.fields.push_back({"bad name", "1", p.u});
  EXPECT_THROW(io::write_particle_snapshot(dir / "a.h5", s), Error);
  s = snapshot_of(p, 0.0);
  s.fields.push_back({"z", "m", p.u});
  EXPECT_THROW(io::write_particle_snapshot(dir / "a.h5", s), Error);
  s = snapshot_of(p, 0.0);
  s.fields.push_back({"connectivity", "1", p.u});
  EXPECT_THROW(io::write_particle_snapshot(dir / "a.h5", s), Error);
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(ParticleSnapshot, UnwritableFolderGivesError) {
  const Particles p(3);
  try {
    io::write_particle_snapshot("/nonexistent_dir_sphflood/p.h5", snapshot_of(p, 0.0));
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent_dir_sphflood/p.h5"), std::string::npos) << e.what();
  }
}

}  // namespace
