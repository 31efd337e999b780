// The spheroid (ellipsoid of revolution about z) of its surface frame (thesis 1.3.1):
//   c = (a cos v cos u, a cos v sin u, c sin v): equatorial radius a, polar semi-axis c,
//   u longitude (periodic), v the parametric (reduced) latitude.
// A triaxial ellipsoid has no orthogonal latitude-longitude chart; the spheroid's is orthogonal
// and its lines of curvature are the chart lines, so K is diagonal:
//   K = diag(c / (a w), a c / w^3),  w = sqrt(a^2 sin^2 v + c^2 cos^2 v),
// (around the axis, along the meridian), and the torsion T = (tan v / w, 0) is non-zero off the
// equator. The poles are chart singularities as for the sphere
// (domain |v| <= pi/2 - kPoleMargin). Project: the nearest point by a 1-D search in the meridian
// plane (SpheroidNearestLatitude, spheroid_conformal.h), global and robust at the poles.
// Atlas: one alternative chart, SpheroidConformalChart (spheroid_conformal.h): the unit sphere's
// latitude chart turned so that its poles lie on S's x axis (as the sphere's second chart), mapped
// onto the spheroid by the conformal map F that keeps longitude and matches isometric latitudes.
// A turned copy of this latitude chart would be a chart of another surface (unless a = c); F keeps
// the second chart orthogonal and for a = c it is the sphere's. Both charts' Regularity is
// cos(latitude) on the same unit sphere in the two turned frames: here cos chi, chi the conformal
// latitude of the point (cos v for a = c), so every point is within 45 degrees of one of the two
// equators, as on the sphere, and the plugin's switching thresholds carry over. (For a prolate
// spheroid chi runs ahead of the geodetic latitude, steeply for a long one: chi = 50 degrees at a
// geodetic 22 degrees for c/a = 5/3, at 2.3 degrees for c/a = 5, so its contact points move to the
// conformal chart well before the latitude chart degrades; for an oblate one chi lags.)
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "plugin/surfaces/surface.h"

namespace biomorph {

class Ellipsoid final : public Surface {
 public:
  static constexpr double kPoleMargin = 1e-6;

  Ellipsoid(double equatorial_radius, double polar_semi_axis);
  std::string Kind() const override { return "ellipsoid"; }
  ChartDerivatives Chart(const Vec2& alpha) const override;
  ChartDomain Domain() const override;
  // Longitude and latitude of the nearest point of the spheroid (clamped to the domain); on the
  // axis the guess's longitude is kept.
  Vec2 Project(const Vec3& p_S, const Vec2& alpha_guess) const override;
  std::vector<std::shared_ptr<const Surface>> AlternativeCharts() const override;
  // cos chi, chi the conformal latitude of the point at parametric latitude v = alpha.y().
  double Regularity(const Vec2& alpha) const override;
  double equatorial_radius() const { return a_; }
  double polar_semi_axis() const { return c_; }

 private:
  double a_, c_;
};

}  // namespace biomorph
