// The per-step computation of an attached model, run from mjcb_passive (plugin.h installs it):
// integrate the contact coordinates once per unit of simulated time, evaluate the virtual springs
// and the tendons, store the outputs in d->userdata (state_layout.h) and add the generalized
// forces to d->qfrc_passive. No heap allocation.
//
// Integration of eta (thesis eq. 2.7) against MuJoCo's clock: the header stamps the simulated
// time of the last integration. A call with d->time > stamp advances eta by
// (d->time - stamp) * eta', re-stamps and then evaluates; a call at the stamped time (RK4 stages
// at the same time, a plain mj_forward) only evaluates; a call with d->time < stamp (the user
// rewound the clock) re-stamps without integrating.
// eta' for the advance is Montana's rate at the previous coordinates (their frames carried by the
// bodies to the current pose) and the CURRENT body velocities: the semi-implicit Euler update
// that matches MuJoCo's own (qpos += h * qvel_new). With Euler the anchors then move by exactly
// the motion MuJoCo integrates, and stay on the true contact point. A rate stored from the
// previous call (previous velocities) would leave both anchors R h w behind the contact point of
// a rolling body: the normal force then acts with that lever arm, a torque that feeds the roll
// (tests/plugin/sphere_rolling_test.cc checks the anchors sit exactly at the lowest point).
// The eta' stored in the state is the rate at the current coordinates and state.
#pragma once

#include <mujoco/mujoco.h>

#include "plugin/mujoco/instance.h"

namespace biomorph {

void ComputePassive(const PluginInstance& instance, const mjModel* m, mjData* d);

// Writes the initialised state: header stamped with d->time, eta = etas[k] (or the instance's
// eta0 when etas is null), every output zero.
void WriteInitialState(const PluginInstance& instance, mjData* d,
                       const ContactCoordinates* etas = nullptr);

}  // namespace biomorph
