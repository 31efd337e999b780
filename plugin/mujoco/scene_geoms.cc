#include "plugin/mujoco/scene_geoms.h"

#include <cmath>

namespace biomorph {

bool AddArrow(mjvScene* scn, const Point3& from, const Point3& to, double width, const Rgba& rgba) {
  if (scn == nullptr || scn->ngeom >= scn->maxgeom) return false;
  double length2 = 0;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(from[i]) || !std::isfinite(to[i])) return false;
    length2 += (to[i] - from[i]) * (to[i] - from[i]);
  }
  if (!(length2 > 0) || !std::isfinite(width) || !(width > 0)) return false;
  mjvGeom* g = scn->geoms + scn->ngeom;
  const float rgba_f[4] = {rgba[0], rgba[1], rgba[2], rgba[3]};
  mjv_initGeom(g, mjGEOM_ARROW, nullptr, nullptr, nullptr, rgba_f);
  const mjtNum from_W[3] = {from[0], from[1], from[2]}, to_W[3] = {to[0], to[1], to[2]};
  mjv_connector(g, mjGEOM_ARROW, width, from_W, to_W);
  // mjv_connector sets size[2] to |to - from|, but MuJoCo's renderer draws an mjGEOM_ARROW of
  // size[2] = s as s/2 long (shaft s/3, head s/6): doubling it puts the drawn tip at `to`.
  g->size[2] *= 2;
  g->category = mjCAT_DECOR;
  g->objtype = mjOBJ_UNKNOWN;
  g->objid = -1;
  g->segid = scn->ngeom;
  g->emission = 0.2f;
  ++scn->ngeom;
  return true;
}

bool AddForceArrow(mjvScene* scn, const Point3& point, const Point3& force, double length_per_newton,
                   double width, const Rgba& rgba) {
  const Point3 tip = {point[0] + length_per_newton * force[0], point[1] + length_per_newton * force[1],
                      point[2] + length_per_newton * force[2]};
  return AddArrow(scn, point, tip, width, rgba);
}

int RecolorTendon(mjvScene* scn, int tendon_id, const Rgba& rgba) {
  if (scn == nullptr) return 0;
  int count = 0;
  for (int i = 0; i < scn->ngeom; ++i) {
    mjvGeom& g = scn->geoms[i];
    if (g.objtype == mjOBJ_TENDON && g.objid == tendon_id) {
      for (int k = 0; k < 4; ++k) g.rgba[k] = rgba[k];
      ++count;
    }
  }
  return count;
}

}  // namespace biomorph
