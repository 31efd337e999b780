#pragma once
// How far a force or tension is from its bounds, in newtons, and one colour map for that margin,
// shared by the contact force arrows (visualize.h) and the tendon colours (render/): red with no
// margin left, yellow at half of kMarginColorScale, green at kMarginColorScale newtons or more,
// magenta when a bound is violated.

#include "plugin/mujoco/scene_geoms.h"

namespace biomorph {

// N: the margin at which the colour is fully green (and half of it yellow).
inline constexpr double kMarginColorScale = 2.0;

// Signed distance (N) of `value` to the nearest of the bounds lo <= hi (either may be infinite):
// min(value - lo, hi - value) (eqs. 3.23-3.24 for a tendon); +infinity with no finite bound,
// -infinity for a NaN value. Throws std::invalid_argument if a bound is NaN or lo > hi.
double BoundMargin(double value, double lo, double hi);

// Smallest margin (N) of a contact force to the thesis' bounds (eqs. 3.20-3.22): the normal
// component f.n >= fmin, the module |f| <= fmax and the friction cone |f - (f.n) n| <= mu f.n
// (`normal`: unit contact normal pointing into the body the force acts on; mu infinite: no cone).
// -infinity for a NaN force. Throws std::invalid_argument if fmin > fmax, a bound is NaN or mu < 0.
double ContactForceMargin(const Point3& force, const Point3& normal, double fmin, double fmax, double mu);

// Colour for a margin in newtons: m < 0 (or NaN) magenta; m in [0, scale] red (0) -> yellow
// (scale / 2) -> green (scale); m > scale green. Throws std::invalid_argument unless scale > 0.
Rgba MarginColor(double margin, double scale = kMarginColorScale, float alpha = 1.0f);

}  // namespace biomorph
