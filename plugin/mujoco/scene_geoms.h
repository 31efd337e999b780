#pragma once
// Helpers that edit an mjvScene with plain numbers: append an arrow (e.g. a contact force),
// recolour the geoms MuJoCo made for a tendon. Used by the contact plugin's visualize callback and
// by the renderer's overlays.

#include <array>

#include <mujoco/mujoco.h>

namespace biomorph {

using Rgba = std::array<float, 4>;
using Point3 = std::array<double, 3>;

// Appends an arrow from `from` to `to` (world frame, m), coloured rgba, as a decoration geom
// (mjCAT_DECOR, objtype mjOBJ_UNKNOWN): the drawn tip is at `to`, the shaft's radius is `width`
// (m; the head's is 1.75 width), as MuJoCo's connector width. MuJoCo's renderer draws an
// mjGEOM_ARROW at half its size[2], so size[2] is twice the length (MuJoCo's own contact-force
// arrows, which do not compensate, appear half as long as vis.map.force says). Returns false and
// leaves the scene unchanged when the scene is full, the arrow has zero length, or a value is not finite.
bool AddArrow(mjvScene* scn, const Point3& from, const Point3& to, double width, const Rgba& rgba);

// An arrow drawn at `point` along `force` (N), `length_per_newton` (m/N) long per newton (as drawn).
bool AddForceArrow(mjvScene* scn, const Point3& point, const Point3& force, double length_per_newton,
                   double width, const Rgba& rgba);

// Sets the colour of every scene geom MuJoCo made for tendon `tendon_id` (objtype mjOBJ_TENDON).
// Returns how many geoms were recoloured (0 when the tendon is not drawn, e.g. mjVIS_TENDON off).
int RecolorTendon(mjvScene* scn, int tendon_id, const Rgba& rgba);

}  // namespace biomorph
