#include "plugin/mujoco/contact_filter.h"

namespace biomorph {

int DefaultContactFilter(const mjModel* m, int geom1, int geom2) {
  const bool compatible = (m->geom_contype[geom1] & m->geom_conaffinity[geom2]) ||
                          (m->geom_contype[geom2] & m->geom_conaffinity[geom1]);
  if (!compatible) return 1;
  const int weld1 = m->body_weldid[m->geom_bodyid[geom1]];
  const int weld2 = m->body_weldid[m->geom_bodyid[geom2]];
  if (weld1 == weld2) return 1;
  const bool filter_parent =
      !(m->opt.disableflags & mjDSBL_FILTERPARENT) && weld1 != 0 && weld2 != 0;
  if (filter_parent) {
    const int weld_parent1 = m->body_weldid[m->body_parentid[weld1]];
    const int weld_parent2 = m->body_weldid[m->body_parentid[weld2]];
    if (weld1 == weld_parent2 || weld2 == weld_parent1) return 1;
  }
  return 0;
}

}  // namespace biomorph
