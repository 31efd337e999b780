// The circular cylinder of radius R about the z axis of its surface frame (thesis 1.3.1):
//   c = (R cos u, R sin u, v), u periodic, |v| <= half_length (may be infinite).
// K = diag(1/R, 0) (convex around the axis, flat along it); T = 0.
#pragma once

#include <limits>
#include <string>

#include "plugin/surfaces/surface.h"

namespace biomorph {

class Cylinder final : public Surface {
 public:
  Cylinder(double radius, double half_length = std::numeric_limits<double>::infinity());
  std::string Kind() const override { return "cylinder"; }
  ChartDerivatives Chart(const Vec2& alpha) const override;
  // Closed form: x = (-sin u, cos u, 0), y = z_S, n = (cos u, sin u, 0), M = diag(R, 1),
  // K = diag(1 / R, 0), T = 0.
  SurfaceGeometry Geometry(const Vec2& alpha) const override;
  ChartDomain Domain() const override;
  // Closed form: the angle of p_S about the axis (the guess's on the axis) and its clamped height.
  Vec2 Project(const Vec3& p_S, const Vec2& alpha_guess) const override;
  double radius() const { return radius_; }

 private:
  double radius_, half_length_;
};

}  // namespace biomorph
