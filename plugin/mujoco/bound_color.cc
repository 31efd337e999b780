#include "plugin/mujoco/bound_color.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace biomorph {

namespace {

void CheckBounds(const char* who, double lo, double hi) {
  if (std::isnan(lo) || std::isnan(hi) || lo > hi) {
    std::ostringstream os;
    os << who << ": invalid bounds [" << lo << ", " << hi << "] (need lo <= hi, neither NaN)";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

double BoundMargin(double value, double lo, double hi) {
  CheckBounds("BoundMargin", lo, hi);
  if (std::isnan(value)) return -HUGE_VAL;
  return std::min(value - lo, hi - value);  // +inf when both bounds are infinite
}

double ContactForceMargin(const Point3& force, const Point3& normal, double fmin, double fmax, double mu) {
  CheckBounds("ContactForceMargin", fmin, fmax);
  if (!(mu >= 0)) {
    std::ostringstream os;
    os << "ContactForceMargin: invalid friction coefficient " << mu << " (need mu >= 0)";
    throw std::invalid_argument(os.str());
  }
  double fn = 0, module2 = 0;
  for (int i = 0; i < 3; ++i) {
    fn += force[i] * normal[i];
    module2 += force[i] * force[i];
  }
  if (std::isnan(fn) || std::isnan(module2)) return -HUGE_VAL;
  const double module = std::sqrt(module2);
  const double tangential = std::sqrt(std::max(0.0, module2 - fn * fn));
  const double normal_margin = fn - fmin;                                       // eq. 3.21
  const double module_margin = fmax - module;                                   // eq. 3.20
  const double cone_margin = std::isinf(mu) ? HUGE_VAL : mu * fn - tangential;  // eq. 3.22
  return std::min({normal_margin, module_margin, cone_margin});
}

Rgba MarginColor(double margin, double scale, float alpha) {
  if (!(scale > 0) || !std::isfinite(scale)) {
    std::ostringstream os;
    os << "MarginColor: invalid scale " << scale << " N (need a finite scale > 0)";
    throw std::invalid_argument(os.str());
  }
  if (!(margin >= 0)) return {1.0f, 0.0f, 1.0f, alpha};  // violated or NaN: magenta
  const double m = std::min(1.0, margin / scale);
  const float r = static_cast<float>(std::min(1.0, 2.0 * (1.0 - m)));
  const float g = static_cast<float>(std::min(1.0, 2.0 * m));
  return {r, g, 0.0f, alpha};
}

}  // namespace biomorph
