// Validation of surface parameters shared by the surface constructors and MakeSurface.
// Internal to plugin/surfaces (installed with the other headers, but not part of the API).
#pragma once

#include <cmath>
#include <sstream>
#include <string>

#include "plugin/surfaces/surface.h"

namespace biomorph {
namespace surface_detail {

// "<kind>: parameter '<name>' <requirement>, got <value>".
[[noreturn]] inline void ThrowBadParameter(const std::string& kind, const std::string& name,
                                           const std::string& requirement, double value) {
  std::ostringstream message;
  message.precision(17);
  message << kind << ": parameter '" << name << "' " << requirement << ", got " << value;
  throw SurfaceError(message.str());
}

// A positive length; infinity allowed only when allow_infinite (a half-extent "unbounded").
inline void RequirePositive(const std::string& kind, const std::string& name, double value,
                            bool allow_infinite = false) {
  const bool ok = value > 0.0 && !std::isnan(value) && (allow_infinite || std::isfinite(value));
  if (!ok) {
    ThrowBadParameter(kind, name,
                      allow_infinite ? "must be positive (or inf)" : "must be positive and finite",
                      value);
  }
}

inline void RequireFinite(const std::string& kind, const std::string& name, double value) {
  if (!std::isfinite(value)) ThrowBadParameter(kind, name, "must be finite", value);
}

}  // namespace surface_detail
}  // namespace biomorph
