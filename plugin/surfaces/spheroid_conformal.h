// The spheroid's second chart (the ellipsoid's atlas, ellipsoid.h): the conformal map F from the
// unit sphere onto the spheroid (a, a, c) about z that keeps the longitude and matches isometric
// latitudes, composed with the unit sphere's latitude chart turned as Sphere::AlternativeCharts
// turns it (poles at +-x_S). A conformal map keeps right angles, so the chart is orthogonal (what
// Surface and Montana's equations need, surface.h, thesis 1.3.1); its poles lie on the spheroid's
// equator, and the spheroid's poles +-z_S on its equator.
//
// The isometric latitude of the spheroid's geodetic latitude phi, with sigma = sin phi,
//   psi(phi) = atanh(sigma) - B(sigma),  B(sigma) = sum_k e^{2k} sigma^{2k-1} / (2k-1),
// that is B = e atanh(e sigma) for an oblate spheroid (e^2 = 1 - c^2/a^2 > 0),
// B = -e' atan(e' sigma) for a prolate one (e'^2 = c^2/a^2 - 1) and B = 0 for the sphere, equals
// the unit sphere's atanh(s) at the sphere latitude chi, s = sin chi. In forms without 0/0 at the
// poles sigma = s = +-1 (tau = tanh B, w = sqrt(a^2 (1 - sigma^2) + c^2 sigma^2)):
//   s(sigma) = (sigma - tau) / (1 - sigma tau),  ds/dsigma = c^2 / (w^2 D^2) > 0,
//   D = cosh B - sigma sinh B = (1 - sigma) cosh B + sigma exp(-B)          (sigma >= 0),
//   F(q) = (a G q_x, a G q_y, c H),  H = sin v = c sigma / w,  G = cos v / cos chi = a D / w
// (v the parametric latitude), G even and H odd in s, both smooth on [-1, 1]. sigma(s) by a
// safeguarded Newton iteration: near the equator on s itself, near the poles on the complements
// 1 - s = (1 - sigma) exp(B) / D with 1 - |q_z| = |q_xy|^2 / (1 + |q_z|). At the pole
// ds/dsigma = exp(2 B(1)): 5.8 for c/a = 3/5, 0.084 for c/a = 5/3, but 1.5e-6 for a long prolate
// spheroid (c/a = 5), whose whole pole cap is the image of a small cap of the sphere: there s
// itself has lost the digits that sigma needs. The chart derivatives follow by the chain rule,
// c_a = DF q_a, c_ab = DF q_ab + D^2F[q_a, q_b], with G, H and their first two s-derivatives from a
// second-order forward jet in sigma (spheroid_conformal.cc). tests/surfaces/ellipsoid_atlas_test.cc
// checks the construction numerically (on the spheroid, orthogonal and conformal, the same normal
// and curvature as the latitude chart, finite differences, the isometric latitudes against B's
// series, the sphere's chart for a = c).
#pragma once

#include <string>

#include "plugin/surfaces/surface.h"

namespace biomorph {

class SpheroidConformalMap {
 public:
  // G, H and their derivatives in s at one height s = q_z of the unit sphere.
  struct Profile {
    double sigma;            // sin of the geodetic latitude
    double G, G_s, G_ss;     // cos v / cos chi
    double H, H_s, H_ss;     // sin v
  };

  SpheroidConformalMap(double equatorial_radius, double polar_semi_axis);
  Profile At(double s) const;
  // The same at 1 - |s| = n (accurate near the poles, where s itself has lost it) and s's sign.
  Profile AtComplement(double n, double sign) const;
  // s(sigma) and the inverse sigma(s), both on [-1, 1].
  double SOfSigma(double sigma) const;
  double SigmaOfS(double s) const;

  // F and its chart derivatives composed with a unit-sphere chart's derivatives q (q.c on the
  // unit sphere).
  ChartDerivatives Compose(const ChartDerivatives& q) const;
  // sin chi and cos chi (the unit sphere's latitude) of the spheroid's point of parametric
  // latitude v in [-pi/2, pi/2]; cos chi computed directly (accurate near the poles).
  void SphereLatitudeOf(double v, double* sin_chi, double* cos_chi) const;
  double a() const { return a_; }
  double c() const { return c_; }

 private:
  // sigma >= 0 and m = 1 - sigma at s >= 0 with n = 1 - s: from s near the equator, from n near
  // the pole (ds/dsigma = exp(2 B(1)) there, small for a long prolate spheroid: sigma from s itself
  // would lose digits).
  void Invert(double s, double n, double* sigma, double* m) const;

  double a_, c_;
  double k_;  // e^2 = 1 - c^2/a^2: > 0 oblate, < 0 prolate, 0 the sphere
  double pole_slope_;  // ds/dsigma at the pole, exp(2 B(1))
};

// The parametric latitude v in [-pi/2, pi/2] of the point (a cos v, c sin v) of the meridian ellipse
// nearest to (rho, z), rho >= 0 (the distance from the axis): the root in [0, pi/2] of the distance's
// derivative for |z| (unique for rho, |z| > 0), by Newton's method safeguarded by bisection; its
// sign is z's. On the axis or in the equatorial plane the end that is a minimum is taken. Robust at
// the poles, where the latitude chart is singular but v is not.
double SpheroidNearestLatitude(double a, double c, double rho, double z);

// The conformal chart c(u', v') = F(q(u', v')), q the unit sphere's chart in the frame S_1 =
// (y_S, z_S, x_S) (Sphere::AlternativeCharts): u' periodic in [-pi, pi), |v'| <= pi/2 - kPoleMargin.
// Regularity = cos v' (the unit sphere's latitude in S_1). Project: the nearest point of the spheroid
// (SpheroidNearestLatitude), its unit-sphere point q, then q's latitude and longitude in S_1.
class SpheroidConformalChart final : public Surface {
 public:
  static constexpr double kPoleMargin = 1e-6;

  SpheroidConformalChart(double equatorial_radius, double polar_semi_axis);
  std::string Kind() const override { return "ellipsoid"; }
  ChartDerivatives Chart(const Vec2& alpha) const override;
  ChartDomain Domain() const override;
  Vec2 Project(const Vec3& p_S, const Vec2& alpha_guess) const override;
  double Regularity(const Vec2& alpha) const override;
  const SpheroidConformalMap& map() const { return map_; }

 private:
  SpheroidConformalMap map_;
};

}  // namespace biomorph
