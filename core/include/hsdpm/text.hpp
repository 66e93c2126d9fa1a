// hsdpm/text.hpp - how numbers are written in the messages of the core and the command, so that
// an error, a progress line and a summary print the same value the same way.
#pragma once

#include <cstdio>
#include <string>

namespace hsdpm {

// Six significant digits, as printf's %g: enough to recognise a value, short enough for a message.
inline std::string number_text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", x);
  return buffer;
}

// Seventeen significant digits: every double written so that it reads back as itself, for
// messages about values that differ in their last bits.
inline std::string exact_number_text(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", x);
  return buffer;
}

}  // namespace hsdpm
