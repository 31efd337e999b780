#pragma once
// How close a value is to its bounds, and a colour for it: green well inside, yellow half-way,
// red at a bound, magenta outside. Used for contact forces and tendon tensions.

#include "plugin/mujoco/scene_geoms.h"

namespace biomorph {

// Signed, normalised distance of `value` to the nearest of the bounds lo <= hi (either may be infinite):
//   both finite:  min(value - lo, hi - value) / ((hi - lo) / 2)   (1 at the middle, 0 at a bound);
//   one finite:   the distance to it divided by `scale` (> 0), capped at 1;
//   none finite:  1.
// Negative outside [lo, hi]; -1 for NaN input. Throws std::invalid_argument if lo > hi or scale <= 0.
double BoundMargin(double value, double lo, double hi, double scale);

// Margin of a contact force against the thesis' bounds: normal component f.n >= fmin and force
// module |f| <= fmax (normal: unit contact normal pointing into the body the force acts on).
// Normalised as in BoundMargin, with the interval [fmin, fmax] (or `scale` when fmax is infinite).
double ContactForceMargin(const Point3& force, const Point3& normal, double fmin, double fmax, double scale);

// Colour for a margin: m < 0 magenta, m in [0, 1] red (0) -> yellow (0.5) -> green (1), m > 1 green.
Rgba MarginColor(double margin, float alpha = 1.0f);

}  // namespace biomorph
