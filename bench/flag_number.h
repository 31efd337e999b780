// The benchmark programs' own numeric flags (--timestep=, --fps=, ...), read before Google
// Benchmark sees the command line.
#pragma once

#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace biomorph::bench {

// The whole of `text` as a finite number that `valid` accepts, else std::invalid_argument
// `FLAG: "TEXT" is not WHAT` (one line, for the program to print and exit with code 2).
template <typename Valid>
double FlagNumber(const std::string& flag, const char* text, const std::string& what, Valid valid) {
  char* end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value) || !valid(value)) {
    throw std::invalid_argument(flag + ": \"" + text + "\" is not " + what);
  }
  return value;
}

}  // namespace biomorph::bench
