// The five surfaces and a factory. Charts (all orthogonal, normal outward):
//   Plane(half_u, half_v)   c = (u, v, 0); n = +z; domain |u| <= half_u, |v| <= half_v
//                           (infinite halves allowed).                         plane.h
//   Sphere(R)               c = R (cos v cos u, cos v sin u, sin v): u longitude (periodic),
//                           v latitude in (-pi/2, pi/2); poles are chart singularities,
//                           covered by the atlas's second chart (poles on x).  sphere.h
//   Cylinder(R, half_len)   c = (R cos u, R sin u, v), axis z; u periodic, |v| <= half_len.
//                                                                              cylinder.h
//   Ellipsoid(a, c)         spheroid (the orthogonal latitude chart needs an axis of revolution):
//                           c = (a cos v cos u, a cos v sin u, c sin v); equatorial radius a,
//                           polar semi-axis c along z; non-zero torsion; poles covered by the
//                           atlas's conformal chart (poles on x).  ellipsoid.h, spheroid_conformal.h
//   Saddle(r_c, a, l)       chapter 4's surface of revolution about z with profile radius
//                           r(v) = r_c + a v^2, c = (r(v) cos u, r(v) sin u, v), |v| <= l/2;
//                           convex around the axis, concave along it for a > 0. saddle.h
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "plugin/surfaces/cylinder.h"
#include "plugin/surfaces/ellipsoid.h"
#include "plugin/surfaces/plane.h"
#include "plugin/surfaces/saddle.h"
#include "plugin/surfaces/sphere.h"
#include "plugin/surfaces/spheroid_conformal.h"
#include "plugin/surfaces/surface.h"

namespace biomorph {

// Builds a surface by kind name from its parameters:
//   plane: [] or [half_u, half_v]; sphere: [R]; cylinder: [R] or [R, half_length];
//   ellipsoid: [a, c]; saddle: [r_c, a, l].
// Throws SurfaceError naming the kind, the parameter and the bad value (unknown kind, wrong
// count, non-positive radius, a saddle whose radius is not positive on its whole length).
std::unique_ptr<Surface> MakeSurface(const std::string& kind, const std::vector<double>& params);

}  // namespace biomorph
