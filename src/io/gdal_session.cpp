// GDAL driver registration and quiet error capture.
#include "sphflood/io/gdal_session.hpp"

#include "sphflood/core/text.hpp"

#include <cpl_error.h>
#include <gdal.h>

#include <mutex>

namespace sphflood::io::detail {

void ensure_gdal_registered() {
  static std::once_flag once;
  std::call_once(once, [] { GDALAllRegister(); });
}

GdalErrorCapture::GdalErrorCapture() {
  CPLErrorReset();
  CPLPushErrorHandler(CPLQuietErrorHandler);
}

GdalErrorCapture::~GdalErrorCapture() { CPLPopErrorHandler(); }

std::string GdalErrorCapture::last_message() const {
  const char* message = CPLGetLastErrorMsg();
  return message ? std::string(message) : std::string{};
}

std::string extent_text(const std::array<double, 4>& e) {
  return "x " + text::format_number(e[0], 12) + " .. " + text::format_number(e[2], 12) + ", y " +
         text::format_number(e[1], 12) + " .. " + text::format_number(e[3], 12);
}

}  // namespace sphflood::io::detail
