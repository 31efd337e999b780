// A MuJoCo state moved along its own motion at constant q', for central differences of what the
// plugin reports (the contact frames, the contacts' relative velocities) in time.
#pragma once

#include <mujoco/mujoco.h>

#include "plugin/mujoco/model_loader.h"

namespace biomorph::test {

// d's state at d->time + dt along its motion at constant q', or (direction -1) the state dt before
// it: the positions moved by mj_integratePos over dt at direction q', the contact coordinates by
// the plugin's own integration of their rates over dt (an mj_forward at the later time), then
// evaluated there with d's velocity (an mj_forward at the same time integrates nothing).
inline DataPtr MovedAlongTheMotion(const mjModel* m, const mjData* d, double dt, double direction) {
  DataPtr moved(mj_copyData(nullptr, m, d));
  mju_scl(moved->qvel, d->qvel, direction, m->nv);
  mj_integratePos(m, moved->qpos, moved->qvel, dt);
  moved->time += dt;
  mj_forward(m, moved.get());
  mju_copy(moved->qvel, d->qvel, m->nv);
  mj_forward(m, moved.get());
  return moved;
}

}  // namespace biomorph::test
