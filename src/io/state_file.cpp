// StateRecord <-> HDF5 through the HDF5 C API: datasets by key path, atomic write, checked read.
#include "sphflood/io/state_file.hpp"

#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "sphflood/core/error.hpp"
#include "sphflood/core/version.hpp"
#include "hdf5_support.hpp"

namespace sphflood::io {
namespace fs = std::filesystem;

namespace {

using detail::Handle;
using detail::QuietHdf5;

constexpr const char* kFormat = "sphflood-state";
// Version 2: the time loop's operators write their own named keys (simulation/removal/...,
// simulation/transport/..., simulation/stability/..., simulation/refinement/...).
constexpr long long kFormatVersion = 2;

std::string with_detail(const std::string& what) {
  const std::string detail = QuietHdf5::message();
  return detail.empty() ? what : what + " (HDF5: " + detail + ")";
}

// Variable-length UTF-8 string type, for texts and string attributes.
Handle string_type() {
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

// ---- writing ----

// Rejects keys HDF5 would interpret differently from what the record means ("a/./b", "/a"), and
// keys that collide: one key in two maps, or a key that is also a group of another key.
void check_keys(const StateRecord& record) {
  std::set<std::string> keys;
  const auto add = [&](const std::string& key) {
    const auto bad = [&](const std::string& why) {
      throw Error(ExitCode::kNumerical, "internal: state key '" + key + "' " + why);
    };
    if (key.empty()) bad("is empty");
    if (key.front() == '/' || key.back() == '/') bad("starts or ends with '/'");
    std::size_t start = 0;
    while (start <= key.size()) {
      const std::size_t end = std::min(key.find('/', start), key.size());
      const std::string_view part(key.data() + start, end - start);
      if (part.empty()) bad("contains '//'");
      if (part == "." || part == "..") bad("contains a '.' or '..' component");
      start = end + 1;
    }
    if (!keys.insert(key).second) bad("appears in more than one of arrays/integers/scalars/texts");
  };
  for (const auto& [key, v] : record.arrays) add(key);
  for (const auto& [key, v] : record.integers) add(key);
  for (const auto& [key, v] : record.scalars) add(key);
  for (const auto& [key, v] : record.texts) add(key);
  for (const std::string& key : keys) {
    const auto next = keys.lower_bound(key + "/");
    if (next != keys.end() && next->starts_with(key + "/"))
      throw Error(ExitCode::kNumerical, "internal: state key '" + key +
                                            "' is both a value and the group of '" + *next + "'");
  }
}

class Writer {
 public:
  Writer(const fs::path& final_path, const fs::path& temporary)
      : path_(final_path),
        file_(H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose),
        link_(H5Pcreate(H5P_LINK_CREATE), H5Pclose) {
    if (!file_.valid()) fail("HDF5 could not create the temporary file " + temporary.string());
    // Groups named in a key ("envelopes/max_depth") are created on the way.
    H5Pset_create_intermediate_group(link_.get(), 1);
  }

  [[noreturn]] void fail(const std::string& what) const {
    throw Error(ExitCode::kBadInput,
                "cannot write state file " + path_.string() + ": " + with_detail(what));
  }

  void attribute(const char* name, const std::string& value) {
    const Handle type = string_type();
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    const Handle attr(H5Acreate2(file_.get(), name, type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose);
    const char* text = value.c_str();
    if (!attr.valid() || H5Awrite(attr.get(), type.get(), &text) < 0)
      fail(std::string("attribute ") + name);
  }

  void attribute(const char* name, long long value) {
    const Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    const Handle attr(H5Acreate2(file_.get(), name, H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                      H5Aclose);
    if (!attr.valid() || H5Awrite(attr.get(), H5T_NATIVE_LLONG, &value) < 0)
      fail(std::string("attribute ") + name);
  }

  // One dataset: `count` elements (scalar dataspace when `scalar`), file type `stored`, memory
  // type `memory`. A zero-length array is a 1-D dataspace of extent 0 with nothing to write.
  void dataset(const std::string& key, hid_t stored, hid_t memory, const void* data,
               std::size_t count, bool scalar) {
    const hsize_t dims[1] = {static_cast<hsize_t>(count)};
    const Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, dims, nullptr), H5Sclose);
    const Handle ds(H5Dcreate2(file_.get(), key.c_str(), stored, space.get(), link_.get(),
                               H5P_DEFAULT, H5P_DEFAULT),
                    H5Dclose);
    if (!ds.valid()) fail("cannot create dataset " + key);
    if ((scalar || count > 0) &&
        H5Dwrite(ds.get(), memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
      fail("cannot write dataset " + key);
  }

  void close() {
    if (!file_.close()) fail("HDF5 could not close (flush) the file");
  }

 private:
  fs::path path_;
  Handle file_;
  Handle link_;
};

// Makes the bytes durable before the rename publishes them: without it a power cut shortly after
// the rename can leave a zero-length file under the final name on some file systems.
bool sync_file(const fs::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  return ::close(fd) == 0 && ok;
}

// ---- reading ----

class Reader {
 public:
  explicit Reader(const fs::path& path) : path_(path) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError("cannot read state file " + path_.string() + ": " + with_detail(what));
  }

  std::string text_of(hid_t object, hid_t type, hid_t space, bool attribute,
                      const std::string& what) const {
    if (H5Tis_variable_str(type) > 0) {
      const Handle memory = string_type();
      char* text = nullptr;
      const herr_t rc = attribute ? H5Aread(object, memory.get(), &text)
                                  : H5Dread(object, memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, &text);
      if (rc < 0) fail("cannot read " + what);
      std::string value = text ? text : "";
      H5Dvlen_reclaim(memory.get(), space, H5P_DEFAULT, &text);
      return value;
    }
    // Fixed-length strings (another writer, e.g. h5py with a bytes value): read and trim at NUL.
    const std::size_t size = H5Tget_size(type);
    std::string value(size, '\0');
    const Handle memory(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(memory.get(), size);
    const herr_t rc = attribute ? H5Aread(object, memory.get(), value.data())
                                : H5Dread(object, memory.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, value.data());
    if (rc < 0) fail("cannot read " + what);
    value.resize(value.find('\0') == std::string::npos ? size : value.find('\0'));
    return value;
  }

  // Returns the format version.
  long long check_format(hid_t file) const {
    const char* expected = "is an HDF5 file but not a sphflood state file (no attribute format = \"" ;
    if (H5Aexists(file, "format") <= 0)
      throw InputError("state file " + path_.string() + " " + expected + kFormat + "\")");
    const Handle attr(H5Aopen(file, "format", H5P_DEFAULT), H5Aclose);
    const Handle type(H5Aget_type(attr.get()), H5Tclose);
    const Handle space(H5Aget_space(attr.get()), H5Sclose);
    if (H5Tget_class(type.get()) != H5T_STRING ||
        text_of(attr.get(), type.get(), space.get(), true, "attribute format") != kFormat)
      throw InputError("state file " + path_.string() + " " + expected + kFormat + "\")");
    // A file without the attribute was written before versions were recorded: version 1.
    long long value = 1;
    if (H5Aexists(file, "format_version") > 0) {
      const Handle version(H5Aopen(file, "format_version", H5P_DEFAULT), H5Aclose);
      if (H5Aread(version.get(), H5T_NATIVE_LLONG, &value) < 0) fail("attribute format_version");
    }
    if (value != kFormatVersion)
      throw InputError("state file " + path_.string() + " has format version " + std::to_string(value) +
                       "; this sphflood reads version " + std::to_string(kFormatVersion) + " only (written by " +
                       (value < kFormatVersion ? "an older" : "a newer") +
                       " sphflood: resume it with that one, or run again from the start)");
    return value;
  }

  void dataset(hid_t file, const std::string& key, StateRecord& record) const {
    const Handle ds(H5Dopen2(file, key.c_str(), H5P_DEFAULT), H5Dclose);
    if (!ds.valid()) fail("cannot open dataset " + key);
    const Handle type(H5Dget_type(ds.get()), H5Tclose);
    const Handle space(H5Dget_space(ds.get()), H5Sclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    const H5S_class_t shape = H5Sget_simple_extent_type(space.get());
    const bool scalar = shape == H5S_SCALAR;
    const bool vector = shape == H5S_SIMPLE && H5Sget_simple_extent_ndims(space.get()) == 1;
    hsize_t n = 0;
    if (vector) H5Sget_simple_extent_dims(space.get(), &n, nullptr);
    const auto read = [&](hid_t memory, void* out) {
      if (H5Dread(ds.get(), memory, H5S_ALL, H5S_ALL, H5P_DEFAULT, out) < 0)
        fail("cannot read dataset " + key + " (truncated or corrupt file?)");
    };
    if (cls == H5T_FLOAT && vector) {
      std::vector<double>& values = record.arrays[key];
      values.resize(n);
      if (n > 0) read(H5T_NATIVE_DOUBLE, values.data());
    } else if (cls == H5T_INTEGER && vector) {
      std::vector<std::int64_t>& values = record.integers[key];
      values.resize(n);
      if (n > 0) read(H5T_NATIVE_INT64, values.data());
    } else if (cls == H5T_FLOAT && scalar) {
      read(H5T_NATIVE_DOUBLE, &record.scalars[key]);
    } else if (cls == H5T_STRING && scalar) {
      record.texts[key] = text_of(ds.get(), type.get(), space.get(), false, "dataset " + key);
    } else {
      throw InputError("state file " + path_.string() + ": dataset " + key +
                       " is neither a 1-D number array nor a scalar or text; not written by "
                       "sphflood");
    }
  }

 private:
  fs::path path_;
};

}  // namespace

void write_state(const fs::path& path, const StateRecord& record) {
  check_keys(record);
  const QuietHdf5 quiet;
  const fs::path temporary = detail::temporary_for(path);
  try {
    Writer out(path, temporary);
    out.attribute("format", kFormat);
    out.attribute("format_version", kFormatVersion);
    out.attribute("software", std::string("sphflood ") + kVersion);
    for (const auto& [key, v] : record.arrays)
      out.dataset(key, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, v.data(), v.size(), false);
    for (const auto& [key, v] : record.integers)
      out.dataset(key, H5T_STD_I64LE, H5T_NATIVE_INT64, v.data(), v.size(), false);
    for (const auto& [key, v] : record.scalars)
      out.dataset(key, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &v, 1, true);
    const Handle text = string_type();
    for (const auto& [key, v] : record.texts) {
      const char* data = v.c_str();
      out.dataset(key, text.get(), text.get(), &data, 1, true);
    }
    out.close();
    if (!sync_file(temporary)) out.fail("cannot flush the temporary file to disk");
    std::error_code ec;
    fs::rename(temporary, path, ec);
    if (ec) out.fail("rename from the temporary file failed: " + ec.message());
  } catch (...) {
    std::error_code ec;
    fs::remove(temporary, ec);
    throw;
  }
}

StateRecord read_state(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec))
    throw InputError("state file " + path.string() +
                     (fs::exists(path, ec) ? " is not a regular file" : " does not exist"));
  const QuietHdf5 quiet;
  const Reader in(path);
  // H5Fis_hdf5 looks for the signature only; a truncated file passes it and fails in H5Fopen,
  // which checks the stored end-of-file address against the real size.
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw InputError("state file " + path.string() +
                     " is not an HDF5 file (corrupt, or not a sphflood checkpoint)");
  const Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) in.fail("HDF5 cannot open it (truncated or corrupt?)");
  const long long version = in.check_format(file.get());

  // Collect dataset paths first: exceptions must not cross HDF5's C callback.
  std::vector<std::string> datasets;
  const herr_t visited = H5Lvisit(
      file.get(), H5_INDEX_NAME, H5_ITER_INC,
      [](hid_t group, const char* name, const H5L_info_t* info, void* out) -> herr_t {
        if (info->type != H5L_TYPE_HARD) return 0;
        const hid_t object = H5Oopen(group, name, H5P_DEFAULT);
        if (object < 0) return -1;
        const bool is_dataset = H5Iget_type(object) == H5I_DATASET;
        H5Oclose(object);
        if (is_dataset) static_cast<std::vector<std::string>*>(out)->emplace_back(name);
        return 0;
      },
      &datasets);
  if (visited < 0) in.fail("cannot list its contents (truncated or corrupt?)");
  StateRecord record;
  for (const std::string& key : datasets) in.dataset(file.get(), key, record);
  record.source = path.string() + " (format version " + std::to_string(version) + ")";
  return record;
}

}  // namespace sphflood::io
