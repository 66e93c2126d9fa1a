// hsdpm/error.hpp - the two kinds of failure the command distinguishes (its exit codes).
#pragma once

#include <stdexcept>

namespace hsdpm {

// Bad input: case or study file, override, plugin parameters, a plugin refused. Exit code 2.
// Messages name the key, the value and what was expected:
//   "particles.density: must be > 0 kg/m^3, got -5".
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A failure while running: the message says what failed and what was saved. Exit code 1.
class RunError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hsdpm
