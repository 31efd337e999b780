// The sphere of radius R centred at the origin of its surface frame (thesis 1.3.1):
//   c = R (cos v cos u, cos v sin u, sin v), u longitude (periodic), v latitude.
// The poles v = +-pi/2 are chart singularities (c_u = 0): the domain stops kPoleMargin short of
// them, Geometry throws SurfaceError at a pole, and near one the u rate of a contact point moving
// at finite speed grows like 1/cos v (M = diag(R cos v, R)). K = I/R; T = (tan v / R, 0).
// Atlas: one alternative chart, the same sphere's chart turned so that its poles lie on S's x
// axis (its frame S_1 = (y_S, z_S, x_S)); every point is within 45 degrees of the equator of one of
// the two. Regularity = cos v.
#pragma once

#include <string>

#include "plugin/surfaces/surface.h"

namespace biomorph {

class Sphere final : public Surface {
 public:
  // Latitude margin (rad) between the chart domain and the poles.
  static constexpr double kPoleMargin = 1e-6;

  explicit Sphere(double radius);
  std::string Kind() const override { return "sphere"; }
  ChartDerivatives Chart(const Vec2& alpha) const override;
  // Closed form: x = (-sin u, cos u, 0), n = the point / R, M = diag(R cos v, R), K = I / R,
  // T = (tan v / R, 0) (for cos v > 0; the signs follow cos v as the chart's do).
  SurfaceGeometry Geometry(const Vec2& alpha) const override;
  // u in [-pi, pi) periodic, |v| <= pi/2 - kPoleMargin.
  ChartDomain Domain() const override;
  // Closed form: longitude and latitude of p_S (clamped to the domain); on the axis the guess's
  // longitude is kept, at the centre the (wrapped, clamped) guess is returned.
  Vec2 Project(const Vec3& p_S, const Vec2& alpha_guess) const override;
  std::vector<std::shared_ptr<const Surface>> AlternativeCharts() const override;
  double Regularity(const Vec2& alpha) const override;
  double radius() const { return radius_; }

 private:
  double radius_;
};

}  // namespace biomorph
