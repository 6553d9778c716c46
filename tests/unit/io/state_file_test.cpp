// Checkpoint files: bit-exact round trip, empty record and arrays, overwrite, clear errors.
#include <gtest/gtest.h>
#include <hdf5.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#include "sphflood/core/error.hpp"
#include "sphflood/io/state_file.hpp"
#include "support/temp_dirs.hpp"

namespace {

using namespace sphflood;
using sphflood::testing::fresh_dir;
namespace fs = std::filesystem;

// Doubles compared by their bits: a round trip must not perturb a single ulp (nor NaN payloads).
void expect_bitwise(const std::vector<double>& a, const std::vector<double>& b, const std::string& key) {
  ASSERT_EQ(a.size(), b.size()) << key;
  for (std::size_t k = 0; k < a.size(); ++k)
    ASSERT_EQ(std::bit_cast<std::uint64_t>(a[k]), std::bit_cast<std::uint64_t>(b[k]))
        << key << "[" << k << "]";
}

StateRecord sample_record() {
  StateRecord r;
  std::vector<double> x(1000);
  for (std::size_t k = 0; k < x.size(); ++k) x[k] = std::sin(0.37 * k) * 1e3 + 1.0 / (k + 3.0);
  r.arrays["simulation/x"] = x;
  r.arrays["simulation/empty"] = {};
  r.arrays["envelopes/max_depth"] = {
      0.0, -0.0, 1e-310 /* subnormal */, std::numeric_limits<double>::max(),
      std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
      std::bit_cast<double>(0x7ff8'0000'0000'1234ULL) /* NaN with a payload */, 0.1 + 0.2};
  r.arrays["top_level"] = {42.0};
  r.integers["simulation/step"] = {0, -1, std::numeric_limits<std::int64_t>::max(),
                                   std::numeric_limits<std::int64_t>::min()};
  r.integers["simulation/ids_empty"] = {};
  r.scalars["simulation/time"] = 600.0000000000001;
  r.scalars["simulation/dt"] = 1.0 / 3.0;
  r.scalars["deep/a/b/c/value"] = -2.5e-300;
  r.texts["run/version"] = "sphflood 0.1.0";
  r.texts["run/empty"] = "";
  r.texts["run/scene"] = "[water]\nlevel = 2772.5  # m, UTF-8: \xc2\xb0\n";
  return r;
}

TEST(StateFile, RoundTripIsBitExactWithGroupsAndEmptyArrays) {
  const auto dir = fresh_dir("state_roundtrip");
  const StateRecord original = sample_record();
  const auto path = dir / "checkpoint.h5";
  io::write_state(path, original);
  const StateRecord back = io::read_state(path);

  ASSERT_EQ(back.arrays.size(), original.arrays.size());
  for (const auto& [key, values] : original.arrays) {
    ASSERT_TRUE(back.arrays.count(key)) << key;
    expect_bitwise(back.arrays.at(key), values, key);
  }
  EXPECT_EQ(back.integers, original.integers);
  ASSERT_EQ(back.scalars.size(), original.scalars.size());
  for (const auto& [key, value] : original.scalars)
    EXPECT_EQ(std::bit_cast<std::uint64_t>(back.scalars.at(key)), std::bit_cast<std::uint64_t>(value))
        << key;
  EXPECT_EQ(back.texts, original.texts);

  // Nothing but the checkpoint is left in the folder (the temporary was renamed).
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir)) names.push_back(entry.path().filename());
  EXPECT_EQ(names, std::vector<std::string>{"checkpoint.h5"});
}

TEST(StateFile, EmptyRecordRoundTrips) {
  const auto dir = fresh_dir("state_empty");
  io::write_state(dir / "empty.h5", StateRecord{});
  EXPECT_TRUE(io::read_state(dir / "empty.h5").empty());
}

TEST(StateFile, OverwriteReplacesTheWholeFile) {
  const auto dir = fresh_dir("state_overwrite");
  const auto path = dir / "state.h5";
  io::write_state(path, sample_record());
  StateRecord second;
  second.scalars["simulation/time"] = 1200.0;
  second.arrays["simulation/x"] = {1.0, 2.0};
  io::write_state(path, second);
  const StateRecord back = io::read_state(path);
  EXPECT_EQ(back, second);  // no key of the first record survives
}

TEST(StateFile, BadKeysAreRefusedBeforeAnythingIsWritten) {
  const auto dir = fresh_dir("state_keys");
  const auto path = dir / "state.h5";
  const auto refused = [&](const StateRecord& r) {
    EXPECT_THROW(io::write_state(path, r), Error);
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(fs::is_empty(dir));
  };
  StateRecord a;
  a.arrays["x"] = {1.0};
  a.scalars["x"] = 1.0;  // same key in two maps
  refused(a);
  StateRecord b;
  b.arrays["sim"] = {1.0};
  b.arrays["sim/x"] = {1.0};  // value and group at once
  refused(b);
  for (const char* key : {"", "/x", "x/", "a//b", "a/./b", "../x"}) {
    StateRecord c;
    c.scalars[key] = 1.0;
    refused(c);
  }
}

void expect_input_error(const fs::path& path, const std::string& fragment) {
  try {
    io::read_state(path);
    ADD_FAILURE() << "no error for " << path;
  } catch (const InputError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(path.string()), std::string::npos) << message;
    EXPECT_NE(message.find(fragment), std::string::npos) << message;
    EXPECT_EQ(e.code(), ExitCode::kBadInput);
  }
}

TEST(StateFile, MissingCorruptTruncatedAndForeignFilesGiveInputErrors) {
  const auto dir = fresh_dir("state_errors");
  expect_input_error(dir / "missing.h5", "does not exist");

  {
    std::ofstream text(dir / "text.h5");
    text << "this is not HDF5\n";
  }
  expect_input_error(dir / "text.h5", "not an HDF5 file");

  // A checkpoint cut in half, as a crash during a plain (non-atomic) copy would leave it.
  const auto whole = dir / "whole.h5";
  io::write_state(whole, sample_record());
  const auto size = fs::file_size(whole);
  fs::copy_file(whole, dir / "truncated.h5");
  fs::resize_file(dir / "truncated.h5", size / 2);
  expect_input_error(dir / "truncated.h5", "cannot read state file");

  // Flipped bytes in the middle of the data: either HDF5 notices (InputError) or the values
  // differ; it must never crash. Metadata corruption (the superblock) must be an InputError.
  fs::copy_file(whole, dir / "bad_superblock.h5");
  {
    std::fstream f(dir / "bad_superblock.h5", std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(8);  // just after the signature: superblock version and sizes
    const char junk[16] = {char(0x7f), char(0x7f), char(0x7f), char(0x7f), char(0x7f), char(0x7f),
                           char(0x7f), char(0x7f), char(0x7f), char(0x7f), char(0x7f), char(0x7f),
                           char(0x7f), char(0x7f), char(0x7f), char(0x7f)};
    f.write(junk, sizeof junk);
  }
  expect_input_error(dir / "bad_superblock.h5", "cannot read state file");

  // An HDF5 file from someone else: valid, but without the format attribute.
  {
    const hid_t file = H5Fcreate((dir / "foreign.h5").c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    H5Fclose(file);
  }
  expect_input_error(dir / "foreign.h5", "not a sphflood state file");

  // A checkpoint of another format version: its keys differ, so it is refused by its version.
  fs::copy_file(whole, dir / "version1.h5");
  {
    const hid_t file = H5Fopen((dir / "version1.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(file, 0);
    const hid_t attr = H5Aopen(file, "format_version", H5P_DEFAULT);
    const long long one = 1;
    EXPECT_GE(H5Awrite(attr, H5T_NATIVE_LLONG, &one), 0);
    H5Aclose(attr);
    H5Fclose(file);
  }
  expect_input_error(dir / "version1.h5", "has format version 1; this sphflood reads version 2 only");
  // A record read back names its file and version for the messages of its reads.
  EXPECT_EQ(io::read_state(whole).source, whole.string() + " (format version 2)");

  fs::create_directories(dir / "folder.h5");
  expect_input_error(dir / "folder.h5", "is not a regular file");
}

}  // namespace
