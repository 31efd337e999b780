// A number as MJCF attribute text, for the plugin tests' scenes and the tools that share them
// (no test framework needed).
#pragma once

#include <cstdio>
#include <string>

namespace biomorph::test {

// Round-trip exact (17 significant digits).
inline std::string Num(double x) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.17g", x);
  return text;
}

}  // namespace biomorph::test
