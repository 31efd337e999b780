#include "plugin/mujoco/visualize.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "plugin/mujoco/bound_color.h"
#include "plugin/mujoco/scene_geoms.h"

namespace biomorph {

int DrawContact(const mjModel* m, const mjvOption* opt, const ContactModel& model, const ContactOutputs& outputs,
                mjvScene* scn) {
  int added = 0;
  // World coordinates: mjv_updateScene adds opt->offset to every scene geom, these included.
  const Vec3& p_W = outputs.p_WC;
  const double meansize = m->stat.meansize;
  if (opt->flags[mjVIS_CONTACTPOINT] && scn->ngeom < scn->maxgeom) {
    // mjv_initGeom takes a cylinder's (radius, half height), as a model geom's size.
    const mjtNum size[3] = {m->vis.scale.contactwidth * meansize, m->vis.scale.contactheight * meansize, 0.0};
    const mjtNum pos[3] = {p_W(0), p_W(1), p_W(2)};
    mjtNum mat[9];
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) mat[3 * i + j] = outputs.R_WC(i, j);
    }
    mjvGeom* g = scn->geoms + scn->ngeom;
    mjv_initGeom(g, mjGEOM_CYLINDER, size, pos, mat, m->vis.rgba.contactpoint);
    g->category = mjCAT_DECOR;
    g->objtype = mjOBJ_UNKNOWN;
    g->objid = -1;
    g->segid = scn->ngeom;
    ++scn->ngeom;
    ++added;
  }
  if (opt->flags[mjVIS_CONTACTFORCE]) {
    const Vec3 f_W = outputs.R_WC * outputs.force.head<3>();
    const Vec3 n_W = outputs.R_WC.col(2);
    const Point3 force = {f_W(0), f_W(1), f_W(2)}, normal = {n_W(0), n_W(1), n_W(2)};
    const Point3 point = {p_W(0), p_W(1), p_W(2)};
    const ContactConfig& c = model.config;
    const double margin = ContactForceMargin(force, normal, c.fmin, c.fmax, c.spring.friction);
    if (AddForceArrow(scn, point, force, ForceArrowScale(m), m->vis.scale.forcewidth * meansize,
                      MarginColor(margin))) {
      ++added;
    }
  }
  return added;
}

double ForceArrowScale(const mjModel* m) {
  return m->stat.meanmass > 0 ? m->vis.map.force / m->stat.meanmass : 0.0;
}

void SetForceArrowScale(mjModel* m, double metres_per_newton) {
  if (!(metres_per_newton > 0) || !std::isfinite(metres_per_newton) || !(m->stat.meanmass > 0)) {
    std::ostringstream os;
    os << "force arrow scale " << metres_per_newton << " m/N (meanmass " << m->stat.meanmass
       << " kg): need a finite scale > 0 and a model with a positive <statistic meanmass>";
    throw std::invalid_argument(os.str());
  }
  m->vis.map.force = static_cast<float>(metres_per_newton * m->stat.meanmass);
}

double FittedForceArrowScale(const mjModel* m, double largest_force, double extent_share) {
  const double scale = ForceArrowScale(m);
  if (!(largest_force > 0) || !std::isfinite(largest_force)) return scale;
  return std::min(scale, extent_share * m->stat.extent / largest_force);
}

}  // namespace biomorph
