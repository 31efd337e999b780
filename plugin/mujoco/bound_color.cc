#include "plugin/mujoco/bound_color.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace biomorph {

namespace {

void CheckBounds(const char* who, double lo, double hi, double scale) {
  if (std::isnan(lo) || std::isnan(hi) || lo > hi || !(scale > 0) || !std::isfinite(scale)) {
    std::ostringstream os;
    os << who << ": invalid bounds [" << lo << ", " << hi << "] or scale " << scale
       << " (need lo <= hi and a finite scale > 0)";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

double BoundMargin(double value, double lo, double hi, double scale) {
  CheckBounds("BoundMargin", lo, hi, scale);
  if (std::isnan(value)) return -1.0;
  const bool lo_finite = std::isfinite(lo), hi_finite = std::isfinite(hi);
  if (lo_finite && hi_finite) {
    const double half = 0.5 * (hi - lo);
    const double d = std::min(value - lo, hi - value);
    if (half <= 0) return d == 0 ? 0.0 : (d < 0 ? -1.0 : 0.0);
    return std::min(1.0, d / half);
  }
  if (lo_finite) return std::min(1.0, (value - lo) / scale);
  if (hi_finite) return std::min(1.0, (hi - value) / scale);
  return 1.0;
}

double ContactForceMargin(const Point3& force, const Point3& normal, double fmin, double fmax, double scale) {
  CheckBounds("ContactForceMargin", fmin, fmax, scale);
  double fn = 0, module2 = 0;
  for (int i = 0; i < 3; ++i) {
    fn += force[i] * normal[i];
    module2 += force[i] * force[i];
  }
  if (std::isnan(fn) || std::isnan(module2)) return -1.0;
  const double module = std::sqrt(module2);
  const double lower = std::isfinite(fmin) ? fn - fmin : HUGE_VAL;
  const double upper = std::isfinite(fmax) ? fmax - module : HUGE_VAL;
  const double d = std::min(lower, upper);
  if (!std::isfinite(d)) return 1.0;
  const double norm = (std::isfinite(fmin) && std::isfinite(fmax)) ? 0.5 * (fmax - fmin) : scale;
  if (norm <= 0) return d == 0 ? 0.0 : (d < 0 ? -1.0 : 0.0);
  return std::min(1.0, d / norm);
}

Rgba MarginColor(double margin, float alpha) {
  if (!(margin >= 0)) return {1.0f, 0.0f, 1.0f, alpha};  // outside the bounds or NaN: magenta
  const double m = std::min(1.0, margin);
  const float r = static_cast<float>(std::min(1.0, 2.0 * (1.0 - m)));
  const float g = static_cast<float>(std::min(1.0, 2.0 * m));
  return {r, g, 0.0f, alpha};
}

}  // namespace biomorph
