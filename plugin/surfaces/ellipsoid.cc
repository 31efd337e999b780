#include "plugin/surfaces/ellipsoid.h"

#include <algorithm>
#include <cmath>

#include "plugin/surfaces/parameter_check.h"
#include "plugin/surfaces/spheroid_conformal.h"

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

Vec2 Ellipsoid::Project(const Vec3& p_S, const Vec2& alpha_guess) const {
  const ChartDomain domain = Domain();
  Vec2 alpha(std::isfinite(alpha_guess.x()) ? alpha_guess.x() : 0.0,
             std::isfinite(alpha_guess.y()) ? alpha_guess.y() : 0.0);
  if (p_S.allFinite()) {
    const double rho = std::hypot(p_S.x(), p_S.y());
    if (rho > 0.0) alpha.x() = std::atan2(p_S.y(), p_S.x());
    alpha.y() = SpheroidNearestLatitude(a_, c_, rho, p_S.z());
  }
  alpha = domain.Wrap(alpha);
  alpha.y() = std::clamp(alpha.y(), domain.lower.y(), domain.upper.y());
  return alpha;
}

std::vector<std::shared_ptr<const Surface>> Ellipsoid::AlternativeCharts() const {
  return {std::make_shared<SpheroidConformalChart>(a_, c_)};
}

double Ellipsoid::Regularity(const Vec2& alpha) const {
  double sin_chi = 0.0, cos_chi = 0.0;
  SpheroidConformalMap(a_, c_).SphereLatitudeOf(std::clamp(alpha.y(), -0.5 * kPi, 0.5 * kPi), &sin_chi, &cos_chi);
  return std::clamp(cos_chi, 0.0, 1.0);
}

}  // namespace biomorph
