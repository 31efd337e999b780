#include "plugin/surfaces/plane.h"

#include <algorithm>

#include "plugin/surfaces/parameter_check.h"

namespace biomorph {

Plane::Plane(double half_u, double half_v) : half_u_(half_u), half_v_(half_v) {
  surface_detail::RequirePositive("plane", "half_u", half_u, /*allow_infinite=*/true);
  surface_detail::RequirePositive("plane", "half_v", half_v, /*allow_infinite=*/true);
}

ChartDerivatives Plane::Chart(const Vec2& alpha) const {
  ChartDerivatives d;
  d.c = Vec3(alpha.x(), alpha.y(), 0.0);
  d.c_u = Vec3::UnitX();
  d.c_v = Vec3::UnitY();
  d.c_uu.setZero();
  d.c_uv.setZero();
  d.c_vv.setZero();
  return d;
}

ChartDomain Plane::Domain() const {
  ChartDomain domain;
  domain.lower = Vec2(-half_u_, -half_v_);
  domain.upper = Vec2(half_u_, half_v_);
  domain.u_periodic = false;
  return domain;
}

Vec2 Plane::Project(const Vec3& p_S, const Vec2& /*alpha_guess*/) const {
  return Vec2(std::clamp(p_S.x(), -half_u_, half_u_), std::clamp(p_S.y(), -half_v_, half_v_));
}

}  // namespace biomorph
