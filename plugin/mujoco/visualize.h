// What biomorph draws into an mjvScene from the contact plugin's visualize callback, which
// mjv_updateScene calls first (so MuJoCo's viewers, Python's renderer and biomorph's own show the
// same), following MuJoCo's own contact conventions:
//  - mjVIS_CONTACTFORCE: the force on O (geom2's body) as an arrow at the contact frame origin,
//    ForceArrowScale(m) = m->vis.map.force / m->stat.meanmass metres per newton long (MuJoCo's
//    contact-force scale; SetForceArrowScale sets it), m->vis.scale.forcewidth * m->stat.meansize
//    wide, coloured by the force's margin to its bounds in newtons (bound_color.h: red at 0 N,
//    yellow at 1 N, green at 2 N or more, magenta violated);
//  - mjVIS_CONTACTPOINT: a flat cylinder at the origin, across the contact normal, in
//    m->vis.rgba.contactpoint, radius m->vis.scale.contactwidth * meansize, half height
//    m->vis.scale.contactheight * meansize (MuJoCo's own contact points' sizes).
// Geoms are decorations (mjCAT_DECOR) in world coordinates (mjv_updateScene shifts every scene
// geom by opt->offset afterwards, these too); a full scene drops them.
#pragma once

#include <mujoco/mujoco.h>

#include "plugin/mujoco/contact_model.h"
#include "plugin/mujoco/contact_state.h"

namespace biomorph {

// Adds contact `model`'s geoms for its outputs to scn. Returns the number of geoms added.
int DrawContact(const mjModel* m, const mjvOption* opt, const ContactModel& model, const ContactOutputs& outputs,
                mjvScene* scn);

// m/N: the length per newton of the force arrows (and of MuJoCo's own contact forces, which MuJoCo
// draws at half of it): m->vis.map.force / m->stat.meanmass; 0 when meanmass is not positive.
double ForceArrowScale(const mjModel* m);

// Sets m->vis.map.force so that ForceArrowScale(m) is metres_per_newton (every viewer of m then
// draws the arrows at that scale). Throws std::invalid_argument unless metres_per_newton is finite
// and > 0 and m->stat.meanmass > 0.
void SetForceArrowScale(mjModel* m, double metres_per_newton);

// The model's scale, shortened if needed so that an arrow of `largest_force` newtons is at most
// `extent_share` of the model's size (m->stat.extent) long: min(ForceArrowScale(m),
// extent_share * extent / largest_force). The model's scale when largest_force is not finite and > 0.
double FittedForceArrowScale(const mjModel* m, double largest_force, double extent_share = 0.3);

}  // namespace biomorph
