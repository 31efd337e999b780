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

SurfaceGeometry Cylinder::Geometry(const Vec2& alpha) const {
  const double cu = std::cos(alpha.x()), su = std::sin(alpha.x());
  const double R = radius_;
  RequireRegularChart(*this, alpha, R, 1.0);  // |c_u| = R, |c_v| = 1
  SurfaceGeometry g;
  g.point = Vec3(R * cu, R * su, alpha.y());
  g.gauss_frame << -su, 0.0, cu,  //
      cu, 0.0, su,                  //
      0.0, 1.0, 0.0;
  g.metric << R, 0.0, 0.0, 1.0;
  g.curvature << 1.0 / R, 0.0, 0.0, 0.0;  // -c_uu.n / R^2 = R / R^2; c_uv = c_vv = 0
  g.torsion << 0.0, 0.0;                  // y = z_S is normal to c_uu and c_uv
  return g;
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
