// Parametric surfaces with orthogonal charts c(u, v) and their geometric parameters
// (thesis 1.3.1, eqs. 1.39-1.41). Everything is expressed in the surface frame S, a frame fixed
// to the body that carries the surface.
//
// Conventions (settled by tests/surfaces):
//  - the normal n = (c_u x c_v) / |c_u x c_v| points OUT of the body (charts are oriented so);
//  - Gauss frame [x y z] = [c_u/|c_u|, c_v/|c_v|, n]                         (eq. 1.40);
//  - metric M = diag(|c_u|, |c_v|)                                            (eq. 1.39);
//  - curvature K = [x y]^T [n_u/|c_u|, n_v/|c_v|]; convex is positive, a sphere of radius R
//    has K = I/R                                                               (eq. 1.41);
//  - torsion T = [c_v^T c_uu / (|c_u|^2 |c_v|), c_v^T c_uv / (|c_u| |c_v|^2)]  (eq. 1.39)
//              = y^T [x_u / |c_u|, x_v / |c_v|]: how x turns toward y along the chart lines
//    (c_v, not the unit y, in eq. 1.39: the units show it, tests/surfaces check it);
//  - Geometry and Normal throw SurfaceError where the chart is singular (c_u x c_v = 0).
//
// Atlas. A surface whose chart has singular points (the sphere's and the ellipsoid's poles)
// declares further charts of the same surface, in the same frame S, that are regular there
// (AlternativeCharts); Regularity(alpha) says how far alpha is from its chart's singular set.
// The sphere's second chart is its own chart turned (PlacedChart); the ellipsoid's is the
// conformal image of the unit sphere's turned chart (spheroid_conformal.h: a turned copy of the
// spheroid's latitude chart would be another surface), orthogonal as every chart here must be.
// In both atlases Regularity is cos(latitude) on one unit sphere in two turned frames, so every
// point is within 45 degrees of one chart's equator. The contact plugin keeps the chart each
// contact point is in and moves a point to the most regular chart when it comes near a singular
// point (mujoco/contact_plugin.h). A surface whose chart is regular everywhere (plane, cylinder,
// saddle) declares none.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "plugin/geometry/types.h"

namespace biomorph {

// Thrown for invalid surface parameters; the message names the parameter and its value.
class SurfaceError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// The chart and its first and second partial derivatives at alpha = (u, v).
struct ChartDerivatives {
  Vec3 c, c_u, c_v, c_uu, c_uv, c_vv;
};

// The geometric parameters of the surface at one point (eqs. 1.39-1.41), in the surface frame.
struct SurfaceGeometry {
  Vec3 point;        // c(alpha)
  Mat3 gauss_frame;  // columns x, y, z = n
  Mat2 metric;       // M
  Mat2 curvature;    // K (symmetric)
  RowVec2 torsion;   // T
};

// The rectangle of chart coordinates where the chart is regular. A periodic coordinate wraps.
struct ChartDomain {
  Vec2 lower, upper;
  bool u_periodic = false;
  bool Contains(const Vec2& alpha) const;
  // Wraps a periodic u into [lower.u, upper.u); leaves other coordinates alone.
  Vec2 Wrap(const Vec2& alpha) const;
};

class Surface {
 public:
  virtual ~Surface() = default;

  // "plane", "sphere", "cylinder", "ellipsoid", "saddle".
  virtual std::string Kind() const = 0;
  virtual ChartDerivatives Chart(const Vec2& alpha) const = 0;
  virtual ChartDomain Domain() const = 0;

  // Geometric parameters at alpha. The default is ChartGeometry; a surface with a closed form
  // (sphere, cylinder, saddle, a placed chart) overrides it with the same values to round-off and
  // the same SurfaceError at the same singular points (tests/surfaces/geometry_test.cc).
  virtual SurfaceGeometry Geometry(const Vec2& alpha) const { return ChartGeometry(alpha); }
  // Geometric parameters from the chart derivatives (generic for every orthogonal chart).
  SurfaceGeometry ChartGeometry(const Vec2& alpha) const;
  Vec3 Point(const Vec2& alpha) const { return Chart(alpha).c; }
  Vec3 Normal(const Vec2& alpha) const;

  // Chart coordinates of the surface point nearest to p_S (a point in the surface frame),
  // starting the search at alpha_guess. Surfaces with a closed form override it.
  virtual Vec2 Project(const Vec3& p_S, const Vec2& alpha_guess) const;

  // The atlas: further charts of this surface (the same point set, the same outward normal,
  // coordinates in the same frame S) that together with this one cover every point with a chart
  // of Regularity >= 1/2 there. Empty (the default) for a chart regular everywhere. Built once
  // (allocates); the charts are Surfaces themselves, with no alternatives of their own.
  virtual std::vector<std::shared_ptr<const Surface>> AlternativeCharts() const { return {}; }
  // How far alpha is from the chart's singular set, in [0, 1]: 1 (the default) for a chart
  // without singular points; for a latitude chart cos(latitude), 0 at a pole (the ellipsoid's:
  // cos of the conformal latitude, the latitude of its point on the unit sphere of its atlas).
  virtual double Regularity(const Vec2& /*alpha*/) const { return 1.0; }
};

// For a closed-form Geometry: throws the SurfaceError ChartGeometry throws at alpha when alpha is
// not finite or the chart's metric |c_u|, |c_v| (norm_u, norm_v; |c_u x c_v| = norm_u norm_v for an
// orthogonal chart) is singular by ChartGeometry's tests. Inline: a Geometry's per-call check;
// ThrowSingularChart builds ChartGeometry's message.
[[noreturn]] void ThrowSingularChart(const Surface& surface, const Vec2& alpha, double norm_u, double norm_v);
inline void RequireRegularChart(const Surface& surface, const Vec2& alpha, double norm_u, double norm_v) {
  // x * 0 is 0 exactly for every finite x (types.h), so one comparison covers the four values.
  const bool finite = (alpha.x() * 0.0 + alpha.y() * 0.0 + norm_u * 0.0 + norm_v * 0.0) == 0.0;
  // GaussVectors' tests (surface.cc) with |c_u x c_v| = |c_u| |c_v|.
  const double shorter = norm_u < norm_v ? norm_u : norm_v, longer = norm_u < norm_v ? norm_v : norm_u;
  if (!finite || !(norm_u * norm_v > 1e-300) || !(shorter > 1e-12 * longer)) {
    ThrowSingularChart(surface, alpha, norm_u, norm_v);
  }
}

// A chart of `inner` placed in the frame S by X_S_Si (inner's own frame S_i in S): c(alpha) =
// X_S_Si c_i(alpha), its derivatives rotated, Project through X_S_Si^-1. A rigid placement keeps
// the chart orthogonal and its normal outward, so Geometry (generic) gives the same M, K, T as the
// inner chart, with the Gauss frame and point carried into S. The sphere's alternative chart is its
// own chart turned (Sphere::AlternativeCharts).
class PlacedChart final : public Surface {
 public:
  PlacedChart(std::shared_ptr<const Surface> inner, const RigidTransform& X_S_Si);
  std::string Kind() const override { return inner_->Kind(); }
  ChartDerivatives Chart(const Vec2& alpha) const override;
  ChartDomain Domain() const override { return inner_->Domain(); }
  Vec2 Project(const Vec3& p_S, const Vec2& alpha_guess) const override;
  // The inner chart's geometry with its point and Gauss frame carried into S.
  SurfaceGeometry Geometry(const Vec2& alpha) const override;
  double Regularity(const Vec2& alpha) const override { return inner_->Regularity(alpha); }
  const RigidTransform& X_S_Si() const { return X_S_Si_; }

 private:
  std::shared_ptr<const Surface> inner_;
  RigidTransform X_S_Si_;
};

}  // namespace biomorph
