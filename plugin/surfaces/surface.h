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
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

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

  // Geometric parameters from the chart derivatives (generic for every orthogonal chart).
  SurfaceGeometry Geometry(const Vec2& alpha) const;
  Vec3 Point(const Vec2& alpha) const { return Chart(alpha).c; }
  Vec3 Normal(const Vec2& alpha) const;

  // Chart coordinates of the surface point nearest to p_S (a point in the surface frame),
  // starting the search at alpha_guess. Surfaces with a closed form override it.
  virtual Vec2 Project(const Vec3& p_S, const Vec2& alpha_guess) const;
};

}  // namespace biomorph
