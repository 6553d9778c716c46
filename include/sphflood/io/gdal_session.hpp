// GDAL start-up and error capture shared by every io source file (internal to sphflood_io).
#pragma once

#include <gdal_priv.h>

#include <array>
#include <filesystem>
#include <memory>
#include <string>

namespace sphflood::io::detail {

// Registers GDAL's drivers once per process.
void ensure_gdal_registered();

// While alive, GDAL errors are captured instead of printed; last_message() returns the most
// recent one (empty if none).
class GdalErrorCapture {
 public:
  GdalErrorCapture();
  ~GdalErrorCapture();
  GdalErrorCapture(const GdalErrorCapture&) = delete;
  GdalErrorCapture& operator=(const GdalErrorCapture&) = delete;
  std::string last_message() const;
};

// Owns an open GDAL dataset; closes it when it goes out of scope.
struct DatasetCloser {
  void operator()(GDALDataset* ds) const {
    if (ds) GDALClose(ds);
  }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

// A path in quotes for messages.
inline std::string quoted(const std::filesystem::path& path) { return "'" + path.string() + "'"; }

// "x min .. max, y min .. max" of an extent {min x, min y, max x, max y}, for messages.
std::string extent_text(const std::array<double, 4>& e);

}  // namespace sphflood::io::detail
