// What biomorph draws into an mjvScene from the contact plugin's visualize callback, which
// mjv_updateScene calls first (so MuJoCo's viewers, Python's renderer and biomorph's own show the
// same), following MuJoCo's own contact conventions:
//  - mjVIS_CONTACTFORCE: the force on O (geom2's body) as an arrow at the contact frame origin,
//    m->vis.map.force / m->stat.meanmass metres per newton long, m->vis.scale.forcewidth *
//    m->stat.meansize wide, coloured by how close the force is to its bounds (bound_color.h:
//    green well inside, red at a bound, magenta outside);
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

}  // namespace biomorph
