// HDF5 helpers shared by the io module's writers and readers (internal): identifiers that
// close themselves, HDF5's error printing silenced, the temporary beside a file being written.
#pragma once

#include <hdf5.h>

#include <filesystem>
#include <string>
#include <utility>

namespace sphflood::io::detail {

// Owns one HDF5 identifier and closes it with the matching H5?close; move-only. Every id the
// code opens goes into one of these, so an exception thrown half-way closes everything and the
// file can be closed (and the temporary removed) cleanly.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, -1)), close_(other.close_) {}
  Handle& operator=(Handle&&) = delete;
  Handle(const Handle&) = delete;
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now and reports whether HDF5 succeeded (closing the file is where data is flushed).
  bool close() { return close_(std::exchange(id_, -1)) >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

// HDF5 prints its whole error stack to stderr by default. While alive, printing is off and the
// stack is cleared, so the innermost message can be put into our own error instead.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &function_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    H5Eclear2(H5E_DEFAULT);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, function_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

  // The most specific description on the error stack ("" when empty): walking upward starts at
  // the function that detected the problem ("truncated file: eof = ...").
  static std::string message() {
    std::string text;
    H5Ewalk2(
        H5E_DEFAULT, H5E_WALK_UPWARD,
        [](unsigned n, const H5E_error2_t* e, void* out) -> herr_t {
          if (n == 0 && e->desc) *static_cast<std::string*>(out) = e->desc;
          return 0;
        },
        &text);
    return text;
  }

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
};

// The temporary a file is written to before it is renamed into place (hidden, same folder, so
// the rename is atomic and a failed write never leaves a half-written file under the real name).
inline std::filesystem::path temporary_for(const std::filesystem::path& path) {
  return path.parent_path() / ("." + path.filename().string() + ".partial");
}

}  // namespace sphflood::io::detail
