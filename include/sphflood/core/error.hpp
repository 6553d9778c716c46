// Error type with an exit code and context: every failure says what, where, and what to do.
#pragma once

#include <stdexcept>
#include <string>

namespace sphflood {

// Documented process exit codes (README, `sphflood --help`).
enum class ExitCode : int {
  kOk = 0,
  kBadInput = 2,   // bad command line, scene, or input file: nothing was computed or written
  kNumerical = 3,  // the simulation failed numerically (NaN, negative depth, time-step collapse)
};

// Base error: a message meant for the user plus the exit code the CLI should return.
class Error : public std::runtime_error {
 public:
  Error(ExitCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ExitCode code() const noexcept { return code_; }

 private:
  ExitCode code_;
};

// Bad input: a file that cannot be read, a value out of range, an unknown key.
class InputError : public Error {
 public:
  explicit InputError(const std::string& message) : Error(ExitCode::kBadInput, message) {}
};

// The numerics broke down; the message carries the diagnosis.
class NumericalError : public Error {
 public:
  explicit NumericalError(const std::string& message) : Error(ExitCode::kNumerical, message) {}
};

}  // namespace sphflood
