#include "plugin/mujoco/collision_check.h"

#include <algorithm>

namespace biomorph {

std::string MujocoCollision(const mjModel* m, int g1, int g2) {
  for (int p = 0; p < m->npair; ++p) {
    if ((m->pair_geom1[p] == g1 && m->pair_geom2[p] == g2) || (m->pair_geom1[p] == g2 && m->pair_geom2[p] == g1)) {
      return "an explicit <contact><pair> names them";
    }
  }
  const bool compatible = (m->geom_contype[g1] & m->geom_conaffinity[g2]) ||
                          (m->geom_contype[g2] & m->geom_conaffinity[g1]);
  if (!compatible) return "";
  const int b1 = m->geom_bodyid[g1], b2 = m->geom_bodyid[g2];
  const int weld1 = m->body_weldid[b1], weld2 = m->body_weldid[b2];
  if (weld1 == weld2) return "";
  if (m->body_dofnum[weld1] == 0 && m->body_dofnum[weld2] == 0) return "";
  if (!(m->opt.disableflags & mjDSBL_FILTERPARENT) && weld1 != 0 && weld2 != 0) {
    if (weld1 == m->body_weldid[m->body_parentid[weld2]] || weld2 == m->body_weldid[m->body_parentid[weld1]]) {
      return "";
    }
  }
  const int signature = (std::min(b1, b2) << 16) + std::max(b1, b2);
  for (int e = 0; e < m->nexclude; ++e) {
    if (m->exclude_signature[e] == signature) return "";
  }
  return "their contype/conaffinity match";
}

}  // namespace biomorph
