#include "plugin/surfaces/saddle.h"

#include <cmath>
#include <sstream>

#include "plugin/surfaces/parameter_check.h"

namespace biomorph {

Saddle::Saddle(double r_c, double a, double length) : r_c_(r_c), a_(a), length_(length) {
  surface_detail::RequirePositive("saddle", "r_c", r_c);
  surface_detail::RequireFinite("saddle", "a", a);
  surface_detail::RequirePositive("saddle", "length", length);
  const double end_radius = ProfileRadius(0.5 * length);
  if (!(end_radius > 0.0)) {
    std::ostringstream requirement;
    requirement.precision(17);
    requirement << "must keep the profile radius r_c + a (l/2)^2 positive (r_c = " << r_c
                << ", length = " << length << ", radius = " << end_radius << ")";
    surface_detail::ThrowBadParameter("saddle", "a", requirement.str(), a);
  }
}

Saddle::Profile Saddle::ProfileAt(const Vec2& alpha) const {
  const double v = alpha.y();
  return Profile{std::cos(alpha.x()), std::sin(alpha.x()), v, ProfileRadius(v), 2.0 * a_ * v, 2.0 * a_};
}

ChartDerivatives Saddle::Chart(const Vec2& alpha) const {
  const Profile pr = ProfileAt(alpha);
  const double cu = pr.cu, su = pr.su, v = pr.v, r = pr.r, r1 = pr.r1, r2 = pr.r2;
  ChartDerivatives d;
  d.c = Vec3(r * cu, r * su, v);
  d.c_u = Vec3(-r * su, r * cu, 0.0);
  d.c_v = Vec3(r1 * cu, r1 * su, 1.0);
  d.c_uu = Vec3(-r * cu, -r * su, 0.0);
  d.c_uv = Vec3(-r1 * su, r1 * cu, 0.0);
  d.c_vv = Vec3(r2 * cu, r2 * su, 0.0);
  return d;
}

SurfaceGeometry Saddle::Geometry(const Vec2& alpha) const {
  const Profile pr = ProfileAt(alpha);
  const double cu = pr.cu, su = pr.su, v = pr.v, r = pr.r, r1 = pr.r1, r2 = pr.r2;
  // |c_u| = |r|, |c_v| = q; c_u x c_v = r (cos u, sin u, -r').
  const double q = std::sqrt(1.0 + r1 * r1);
  const double norm_u = std::abs(r);
  RequireRegularChart(*this, alpha, norm_u, q);
  const double sign = r > 0.0 ? 1.0 : -1.0;
  const double inverse_q = 1.0 / q;
  SurfaceGeometry g;
  g.point = Vec3(r * cu, r * su, v);
  const double y_t = r1 * inverse_q;  // y's radial component; n's axial one is -sign y_t
  g.gauss_frame << -sign * su, y_t * cu, sign * cu * inverse_q,  //
      sign * cu, y_t * su, sign * su * inverse_q,                  //
      0.0, inverse_q, -sign * y_t;
  g.metric << norm_u, 0.0, 0.0, q;
  // K: -c_uu.n / r^2 = 1 / (|r| q), c_uv.n = 0, -c_vv.n / q^2 = -sign r'' / q^3.
  g.curvature << inverse_q / norm_u, 0.0, 0.0, -sign * r2 * inverse_q * inverse_q * inverse_q;
  // T = (y.c_uu / r^2, y.c_uv / (|r| q)) = (-r r' / (q r^2), 0).
  g.torsion << -y_t / r, 0.0;
  return g;
}

ChartDomain Saddle::Domain() const {
  ChartDomain domain;
  domain.lower = Vec2(-kPi, -0.5 * length_);
  domain.upper = Vec2(kPi, 0.5 * length_);
  domain.u_periodic = true;
  return domain;
}

}  // namespace biomorph
