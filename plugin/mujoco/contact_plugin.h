// One biomorph.contact instance: a virtual-spring rolling contact between two geoms (thesis
// 2.5.1). MuJoCo calls it as a passive-force plugin: Compute runs at the end of mj_passive (inside
// mj_fwdVelocity, after mj_comVel and mj_tendon), integrates the contact coordinates, evaluates the
// spring and adds its wrenches to d->qfrc_passive. No heap allocation, no exception, in Compute.
//
// Integration of eta (thesis eq. 2.7), driven by the pose change. The state keeps, with eta, the
// relative pose X_So_Sf of the two surface frames that eta belongs to (contact_state.h). An
// evaluation takes the displacement from that pose to the present one, X_prev^-1 X_now, as one
// screw xi = Log(X_prev^-1 X_now) (the constant body twist of S_f relative to S_o over the step)
// and carries eta along it by Montana's equations, integrated to second order by the explicit
// midpoint rule (AdvanceAlongScrew, kinematics/contact_kinematics.h: the twist at each stage is
// xi carried to the stage's Gauss frame of f). So the anchors follow the motion MuJoCo actually
// integrated, whatever the integrator and whatever else changed qpos, and a rolling loop is
// followed to O(h^2) (tests/plugin/rolling_order_test.cc: order 2.00 under Euler, implicitfast,
// implicit and RK4). The step's duration does not enter; neither does the clock. The contacts'
// rolling forms of Montana's equations take the relative rotation alone, so only the screw's
// rotation part is computed. A relative rotation below 1e-12 rad is round-off: it advances
// nothing and leaves the committed pose, so that a repeated evaluation at one pose gives bitwise
// the same result.
//   Commit. MuJoCo ends every integrator's step with mj_advance, which calls the plugin's advance
// callback (register.cc) after qpos, qvel and time are updated: it marks the step completed in the
// state. The next evaluation (the next mj_step's forward, or an mj_forward, mj_step1) commits: it
// carries eta to its pose, rolls away the misalignment the last commit left (below) and keeps the
// new eta, pose and charts in the state. Every other evaluation (RK4's three stages, a repeated
// mj_forward, mj_forward after a qpos set by hand, mj_inverse) evaluates at eta carried from the
// committed pose to its own, without the misalignment correction, and keeps nothing: the same pose
// gives the same result, and RK4's stages see anchors that followed their poses. A restored state
// (mj_setState, mj_copyData) carries the pose and the mark with it.
//   Drift correction: the deflection's unconstrained rotations (the normals' misalignment; a point
// contact's spin) have no spring to hold them, so the integration error would accumulate there and
// move the anchors off the true contact point; a commit rolls (spins) the misalignment left by the
// last commit away within its step, as the extra relative rotation -phi of L_f relative to L_o.
//   Atlas: after the advance, a contact point beyond 50 degrees of latitude of its chart (the
// sphere's; of conformal latitude the spheroid's; surfaces/surface.h, Regularity < cos 50 deg)
// moves to the most regular chart of its surface's atlas: the same point (its coordinates in the
// other chart) and psi turned by the angle between the two charts' Gauss x axes (ChangeChart), so
// the spring's deflection and wrench
// are unchanged in the world; C_f's tangent axes (the output frame) turn about the same normal
// when surface 1 switches. No user choice of frame keeps a sphere's or a spheroid's contact off its
// poles.
//   With passive_rolling the advance's work on the spring is removed after it (RemoveRollingWork).
// An open unilateral contact re-seats its anchors at the nearest points instead of rolling them.
// The eta' in the outputs is Montana's rate at the evaluated coordinates and state.
//
// Seating. After a reset (mj_resetData, mj_resetDataKeyframe, a fresh mjData) the state holds the
// initial coordinates eta0 and is unseated; the first evaluation then seats the anchors at the
// contact point of its pose (the same search as at the initial pose, keeping any configured alpha1,
// alpha2, psi), so a keyframe or a qpos set by hand starts with relaxed springs; a point found near
// a singular point of chart 0 moves to its atlas's best chart (and is refined there). At qpos0 that
// gives eta0 again. The seating evaluation commits, like one after a completed step. When the pose has no closed contact within the tolerance, eta0 is kept and the status
// says so (kNotSeated). ReseatContacts (plant.h) unseats every contact of an mjData.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>
#include <vector>

#include "plugin/mujoco/contact_model.h"
#include "plugin/mujoco/contact_state.h"
#include "plugin/mujoco/evaluation_runner.h"
#include "plugin/mujoco/implicit_integration.h"
#include "plugin/kinematics/montana_memo.h"
#include "plugin/surfaces/geometry_memo.h"

namespace biomorph {

// The wrench an evaluation found, which its instance applies (world frame, at `point`; on O, F
// gets the opposite).
struct ContactWrench {
  bool apply = false;
  Vec3 force_O_W = Vec3::Zero(), moment_O_W = Vec3::Zero(), point = Vec3::Zero();
};

class ContactPlugin;

// The model's first contact instance's batch (evaluation_runner.h): its runner (null: none) and
// every contact instance of the mjData with its state, gathered at the first batch (capacity:
// nplugin).
struct ContactBatch {
  EvaluationRunner* runner = nullptr;
  std::vector<ContactPlugin*> members;
  std::vector<mjtNum*> states;
  int count = 0;
};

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
  // with the spring's linearization (implicit_integration.h), the wrench's application and, in the
  // model's last biomorph instance, the implicit system's latch. With a runner set on the model's
  // first contact instance, that instance's Compute evaluates every contact instance first
  // (evaluation_runner.h), and each Compute then applies its instance's wrench.
  void Compute(const mjModel* m, mjData* d, mjtNum* state);
  // The batch's runner (set on the model's first contact instance; SetContactEvaluationRunner).
  void set_evaluation_runner(EvaluationRunner* runner) { batch_.runner = runner; }
  // The advance callback (MuJoCo's mj_advance, after qpos, qvel and time were updated): marks the
  // step completed, so that the next evaluation commits its coordinates.
  static void StepCompleted(mjtNum* state);

  // The springs' implicit step (implicit_integration.h): the linearization and, for the owner
  // (the model's last biomorph instance), the system; Advance runs in MuJoCo's mj_advance.
  const ImplicitElement& implicit_element() const { return implicit_element_; }
  void set_integrator(std::unique_ptr<ImplicitIntegrator> integrator) { integrator_ = std::move(integrator); }
  ImplicitIntegrator* integrator() const { return integrator_.get(); }
  void Advance(const mjModel* m, mjData* d) {
    if (integrator_) integrator_->Advance(m, d);
  }

 private:
  // The evaluation without the wrench's application: reads d, writes this instance's state (a
  // commit), outputs, wrench_ and linearization only, so instances may be evaluated at once.
  void Evaluate(const mjModel* m, const mjData* d, mjtNum* state);
  void EvaluateBatch(const mjModel* m, mjData* d);

  ContactModel model_;
  ContactOutputs outputs_;
  ContactWrench wrench_;   // the last evaluation's
  bool evaluated_ = false;  // the batch evaluated this instance for the Compute to come
  ContactBatch batch_;
  ImplicitElement implicit_element_;
  std::unique_ptr<ImplicitIntegrator> integrator_;
  GeometryMemo memo_[2];  // per side (f, o): the geometries of the last evaluations' points
  MontanaMemo montana_memo_;  // the map of Montana's equations at the last evaluations' points
};

// The contact frame C (origin: midpoint of the anchors; axes: C_f) of `model` at coordinates eta,
// in the charts chart[0] (f) and chart[1] (o) of the surfaces' atlases (the state's kChart; an
// index out of range reads as chart 0), on d's present geom poses (after mj_kinematics). Throws
// SurfaceError at a singular chart point.
RigidTransform ContactFrameAt(const ContactModel& model, const mjData* d, const ContactCoordinates& eta,
                              const int chart[2]);

}  // namespace biomorph
