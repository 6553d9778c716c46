// GDAL start-up and error capture shared by every io source file (internal to sphflood_io).
#pragma once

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

}  // namespace sphflood::io::detail
