// The saddle of thesis chapter 4 (the hyperboloid-like joint surface): a surface of revolution
// about the z axis of its surface frame with parabolic profile radius r(v) = r_c + a v^2,
//   c = (r(v) cos u, r(v) sin u, v),  u periodic,  |v| <= l/2.
// With outward normal n = (cos u, sin u, -r') / sqrt(1 + r'^2), r' = 2 a v, the chart lines are
// lines of curvature and
//   K = diag(1 / (r sqrt(1 + r'^2)), -r'' / (1 + r'^2)^(3/2)),  r'' = 2a:
// convex around the axis (K_uu > 0) and, for a > 0, concave along it (K_vv < 0): a saddle, the
// waist (r = r_c) at v = 0. For a < 0 it is a barrel, convex both ways.
// T = (-r' / (r sqrt(1 + r'^2)), 0): non-zero off the waist.
#pragma once

#include <string>

#include "plugin/surfaces/surface.h"

namespace biomorph {

class Saddle final : public Surface {
 public:
  // Throws SurfaceError unless r_c > 0, l > 0 and r(+-l/2) = r_c + a (l/2)^2 > 0.
  Saddle(double r_c, double a, double length);
  std::string Kind() const override { return "saddle"; }
  ChartDerivatives Chart(const Vec2& alpha) const override;
  // Closed form (r = r(v) > 0, r' = 2 a v, q = sqrt(1 + r'^2)): x = (-sin u, cos u, 0),
  // y = (r' cos u, r' sin u, 1) / q, n = (cos u, sin u, -r') / q, M = diag(r, q),
  // K = diag(1 / (r q), -2 a / q^3), T = (-r' / (q r), 0).
  SurfaceGeometry Geometry(const Vec2& alpha) const override;
  ChartDomain Domain() const override;
  double ProfileRadius(double v) const { return r_c_ + a_ * v * v; }

 private:
  // At alpha = (u, v): cos u, sin u, v, the profile radius r(v) and its derivatives r', r''.
  struct Profile {
    double cu, su, v, r, r1, r2;
  };
  Profile ProfileAt(const Vec2& alpha) const;

  double r_c_, a_, length_;
};

}  // namespace biomorph
