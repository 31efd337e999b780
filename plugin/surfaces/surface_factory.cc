// MakeSurface: a surface by kind name and parameter list (the MJCF `surface*` / `params*` keys).
#include <sstream>

#include "plugin/surfaces/surfaces.h"

namespace biomorph {

namespace {

[[noreturn]] void ThrowCount(const std::string& kind, const char* expected, size_t got) {
  std::ostringstream message;
  message << "MakeSurface: kind '" << kind << "' takes " << expected << ", got " << got
          << " parameter" << (got == 1 ? "" : "s");
  throw SurfaceError(message.str());
}

}  // namespace

std::unique_ptr<Surface> MakeSurface(const std::string& kind, const std::vector<double>& params) {
  const size_t n = params.size();
  if (kind == "plane") {
    if (n == 0) return std::make_unique<Plane>();
    if (n == 2) return std::make_unique<Plane>(params[0], params[1]);
    ThrowCount(kind, "0 or 2 parameters [half_u, half_v]", n);
  }
  if (kind == "sphere") {
    if (n == 1) return std::make_unique<Sphere>(params[0]);
    ThrowCount(kind, "1 parameter [radius]", n);
  }
  if (kind == "cylinder") {
    if (n == 1) return std::make_unique<Cylinder>(params[0]);
    if (n == 2) return std::make_unique<Cylinder>(params[0], params[1]);
    ThrowCount(kind, "1 or 2 parameters [radius, half_length]", n);
  }
  if (kind == "ellipsoid") {
    if (n == 2) return std::make_unique<Ellipsoid>(params[0], params[1]);
    ThrowCount(kind, "2 parameters [equatorial_radius, polar_semi_axis]", n);
  }
  if (kind == "saddle") {
    if (n == 3) return std::make_unique<Saddle>(params[0], params[1], params[2]);
    ThrowCount(kind, "3 parameters [r_c, a, length]", n);
  }
  throw SurfaceError("MakeSurface: unknown surface kind '" + kind +
                     "' (expected plane, sphere, cylinder, ellipsoid or saddle)");
}

}  // namespace biomorph
