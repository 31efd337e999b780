#include "plugin/surfaces/ellipsoid.h"

#include <cmath>

#include "plugin/surfaces/parameter_check.h"

namespace biomorph {

Ellipsoid::Ellipsoid(double equatorial_radius, double polar_semi_axis)
    : a_(equatorial_radius), c_(polar_semi_axis) {
  surface_detail::RequirePositive("ellipsoid", "equatorial_radius", equatorial_radius);
  surface_detail::RequirePositive("ellipsoid", "polar_semi_axis", polar_semi_axis);
}

ChartDerivatives Ellipsoid::Chart(const Vec2& alpha) const {
  const double cu = std::cos(alpha.x()), su = std::sin(alpha.x());
  const double cv = std::cos(alpha.y()), sv = std::sin(alpha.y());
  const double a = a_, c = c_;
  ChartDerivatives d;
  d.c = Vec3(a * cv * cu, a * cv * su, c * sv);
  d.c_u = Vec3(-a * cv * su, a * cv * cu, 0.0);
  d.c_v = Vec3(-a * sv * cu, -a * sv * su, c * cv);
  d.c_uu = Vec3(-a * cv * cu, -a * cv * su, 0.0);
  d.c_uv = Vec3(a * sv * su, -a * sv * cu, 0.0);
  d.c_vv = Vec3(-a * cv * cu, -a * cv * su, -c * sv);
  return d;
}

ChartDomain Ellipsoid::Domain() const {
  ChartDomain domain;
  domain.lower = Vec2(-kPi, -(0.5 * kPi - kPoleMargin));
  domain.upper = Vec2(kPi, 0.5 * kPi - kPoleMargin);
  domain.u_periodic = true;
  return domain;
}

}  // namespace biomorph
