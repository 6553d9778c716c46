// The message of the InputError a call throws, for tests of what bad input is told.
#pragma once

#include <functional>
#include <string>

#include "sphflood/core/error.hpp"

namespace sphflood::testing {

// The message of the InputError `f` throws; "" when it throws none.
inline std::string input_error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace sphflood::testing
