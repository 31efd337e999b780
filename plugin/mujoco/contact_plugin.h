// One biomorph.contact instance: a virtual-spring rolling contact between two geoms (thesis
// 2.5.1). MuJoCo calls it as a passive-force plugin: Compute runs at the end of mj_passive (inside
// mj_fwdVelocity, after mj_comVel and mj_tendon), integrates the contact coordinates, evaluates the
// spring and adds its wrenches to d->qfrc_passive. No heap allocation, no exception, in Compute.
//
// Integration of eta (thesis eq. 2.7) against MuJoCo's clock: the state stamps the simulated time
// of the last integration. An evaluation with d->time > stamp advances eta by
// (d->time - stamp) * eta', re-stamps and then evaluates; one at the stamped time (RK4 stages at
// the same time, a plain mj_forward) only evaluates; one with d->time < stamp (the clock was
// rewound) re-stamps without integrating. So eta is integrated once per unit of simulated time
// whatever the integrator (Euler: one evaluation per step; RK4: four, at the stage times).
// eta' for the advance is Montana's rate at the previous coordinates (their frames carried by the
// bodies to the current pose) and the CURRENT body velocities: the semi-implicit Euler update that
// matches MuJoCo's own (qpos += h * qvel_new). With Euler the anchors then move by exactly the
// motion MuJoCo integrates, and stay on the true contact point. A rate from the previous
// evaluation (previous velocities) would leave both anchors R h w behind the contact point of a
// rolling body: the normal force then acts with that lever arm, a torque that feeds the roll
// (tests/plugin/sphere_rolling_test.cc checks the anchors sit exactly at the lowest point).
// The eta' in the outputs is the rate at the current coordinates and state.
//
// Seating. After a reset (mj_resetData, mj_resetDataKeyframe, a fresh mjData) the state holds the
// initial coordinates eta0 and is unseated; the first evaluation then seats the anchors at the
// contact point of its pose (the same search as at the initial pose, keeping any configured alpha1,
// alpha2, psi), so a keyframe or a qpos set by hand starts with relaxed springs. At qpos0 that gives
// eta0 again. When the pose has no closed contact within the tolerance, eta0 is kept and the status
// says so (kNotSeated). ReseatContacts (plant.h) unseats every contact of an mjData.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>

#include "plugin/mujoco/contact_model.h"
#include "plugin/mujoco/contact_state.h"
#include "plugin/mujoco/implicit_integration.h"

namespace biomorph {

class ContactPlugin {
 public:
  // Validates the instance and computes its constants at the initial pose. d: an mjData of m whose
  // kinematics are those of qpos0. Throws ConfigError.
  ContactPlugin(const mjModel* m, const mjData* d, int instance);

  const ContactModel& model() const { return model_; }
  const ContactOutputs& outputs() const { return outputs_; }
  ContactOutputs& mutable_outputs() { return outputs_; }

  // The state after a reset: eta0, unseated, closed, no misalignment; outputs cleared.
  void Reset(mjtNum* state);
  // The per-step evaluation (see above). state: this instance's d->plugin_state entries. Ends
  // with the spring's linearization (implicit_integration.h) and, in the model's last biomorph
  // instance, the implicit system's latch.
  void Compute(const mjModel* m, mjData* d, mjtNum* state);

  // The springs' implicit step (implicit_integration.h): the linearization and, for the owner
  // (the model's last biomorph instance), the system; Advance runs in MuJoCo's mj_advance.
  const ImplicitElement& implicit_element() const { return implicit_element_; }
  void set_integrator(std::unique_ptr<ImplicitIntegrator> integrator) { integrator_ = std::move(integrator); }
  ImplicitIntegrator* integrator() const { return integrator_.get(); }
  void Advance(const mjModel* m, mjData* d) {
    if (integrator_) integrator_->Advance(m, d);
  }

 private:
  ContactModel model_;
  ContactOutputs outputs_;
  ImplicitElement implicit_element_;
  std::unique_ptr<ImplicitIntegrator> integrator_;
};

// The contact frame C (origin: midpoint of the anchors; axes: C_f) of `model` at coordinates eta
// on d's present geom poses (after mj_kinematics). Throws SurfaceError at a singular chart point.
RigidTransform ContactFrameAt(const ContactModel& model, const mjData* d, const ContactCoordinates& eta);

}  // namespace biomorph
