#include "plugin/surfaces/cylinder.h"

#include <algorithm>
#include <cmath>

#include "plugin/surfaces/parameter_check.h"

namespace biomorph {

Cylinder::Cylinder(double radius, double half_length)
    : radius_(radius), half_length_(half_length) {
  surface_detail::RequirePositive("cylinder", "radius", radius);
  surface_detail::RequirePositive("cylinder", "half_length", half_length, /*allow_infinite=*/true);
}

ChartDerivatives Cylinder::Chart(const Vec2& alpha) const {
  const double cu = std::cos(alpha.x()), su = std::sin(alpha.x());
  const double R = radius_;
  ChartDerivatives d;
  d.c = Vec3(R * cu, R * su, alpha.y());
  d.c_u = Vec3(-R * su, R * cu, 0.0);
  d.c_v = Vec3::UnitZ();
  d.c_uu = Vec3(-R * cu, -R * su, 0.0);
  d.c_uv.setZero();
  d.c_vv.setZero();
  return d;
}

ChartDomain Cylinder::Domain() const {
  ChartDomain domain;
  domain.lower = Vec2(-kPi, -half_length_);
  domain.upper = Vec2(kPi, half_length_);
  domain.u_periodic = true;
  return domain;
}

Vec2 Cylinder::Project(const Vec3& p_S, const Vec2& alpha_guess) const {
  const ChartDomain domain = Domain();
  Vec2 alpha(std::isfinite(alpha_guess.x()) ? alpha_guess.x() : 0.0, p_S.z());
  if (std::hypot(p_S.x(), p_S.y()) > 0.0) alpha.x() = std::atan2(p_S.y(), p_S.x());
  alpha = domain.Wrap(alpha);
  alpha.y() = std::clamp(alpha.y(), -half_length_, half_length_);
  return alpha;
}

}  // namespace biomorph
