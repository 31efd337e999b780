#include "plugin/surfaces/sphere.h"

#include <algorithm>
#include <cmath>

#include "plugin/surfaces/parameter_check.h"

namespace biomorph {

Sphere::Sphere(double radius) : radius_(radius) {
  surface_detail::RequirePositive("sphere", "radius", radius);
}

ChartDerivatives Sphere::Chart(const Vec2& alpha) const {
  const double cu = std::cos(alpha.x()), su = std::sin(alpha.x());
  const double cv = std::cos(alpha.y()), sv = std::sin(alpha.y());
  const double R = radius_;
  ChartDerivatives d;
  d.c = R * Vec3(cv * cu, cv * su, sv);
  d.c_u = R * Vec3(-cv * su, cv * cu, 0.0);
  d.c_v = R * Vec3(-sv * cu, -sv * su, cv);
  d.c_uu = R * Vec3(-cv * cu, -cv * su, 0.0);
  d.c_uv = R * Vec3(sv * su, -sv * cu, 0.0);
  d.c_vv = R * Vec3(-cv * cu, -cv * su, -sv);
  return d;
}

SurfaceGeometry Sphere::Geometry(const Vec2& alpha) const {
  const double cu = std::cos(alpha.x()), su = std::sin(alpha.x());
  const double cv = std::cos(alpha.y()), sv = std::sin(alpha.y());
  const double R = radius_;
  // |c_u| = R |cos v|, |c_v| = R; c_u x c_v = R^2 cos v (cos v cos u, cos v sin u, sin v).
  const double norm_u = R * std::abs(cv);
  RequireRegularChart(*this, alpha, norm_u, R);
  const double sign = cv > 0.0 ? 1.0 : -1.0;
  SurfaceGeometry g;
  g.point = R * Vec3(cv * cu, cv * su, sv);
  g.gauss_frame << -sign * su, -sv * cu, sign * cv * cu,  //
      sign * cu, -sv * su, sign * cv * su,                  //
      0.0, cv, sign * sv;
  g.metric << norm_u, 0.0, 0.0, R;
  // K = -[c_uu.n / |c_u|^2, c_uv.n / (|c_u| |c_v|); ., c_vv.n / |c_v|^2], with c_uv.n = 0.
  const double k = sign / R;
  g.curvature << k, 0.0, 0.0, k;
  // T = (y.c_uu / |c_u|^2, y.c_uv / (|c_u| |c_v|)) = (R sin v cos v / (R cos v)^2, 0).
  g.torsion << sv / (R * cv), 0.0;
  return g;
}

ChartDomain Sphere::Domain() const {
  ChartDomain domain;
  domain.lower = Vec2(-kPi, -(0.5 * kPi - kPoleMargin));
  domain.upper = Vec2(kPi, 0.5 * kPi - kPoleMargin);
  domain.u_periodic = true;
  return domain;
}

Vec2 Sphere::Project(const Vec3& p_S, const Vec2& alpha_guess) const {
  const ChartDomain domain = Domain();
  Vec2 alpha(std::isfinite(alpha_guess.x()) ? alpha_guess.x() : 0.0,
             std::isfinite(alpha_guess.y()) ? alpha_guess.y() : 0.0);
  const double rho = std::hypot(p_S.x(), p_S.y());
  if (rho > 0.0) {
    alpha = Vec2(std::atan2(p_S.y(), p_S.x()), std::atan2(p_S.z(), rho));
  } else if (p_S.z() != 0.0) {
    alpha.y() = std::copysign(0.5 * kPi, p_S.z());
  }
  alpha = domain.Wrap(alpha);
  alpha.y() = std::clamp(alpha.y(), domain.lower.y(), domain.upper.y());
  return alpha;
}

std::vector<std::shared_ptr<const Surface>> Sphere::AlternativeCharts() const {
  // S_1's axes in S: x_1 = y_S, y_1 = z_S, z_1 = x_S (the poles of chart 1 at +-x_S, on chart 0's
  // equator; chart 0's poles +-z_S on chart 1's equator).
  RigidTransform X_S_S1 = RigidTransform::Identity();
  X_S_S1.linear() << 0.0, 0.0, 1.0,  //
      1.0, 0.0, 0.0,                  //
      0.0, 1.0, 0.0;
  return {std::make_shared<PlacedChart>(std::make_shared<Sphere>(radius_), X_S_S1)};
}

double Sphere::Regularity(const Vec2& alpha) const { return std::clamp(std::cos(alpha.y()), 0.0, 1.0); }

}  // namespace biomorph
