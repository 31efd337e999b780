// The thesis's hand controller on a MuJoCo model with biomorph's plugins, stepped explicitly: no
// MuJoCo callback, no global state, one controller per mjData.
//
//   biomorph::ModelPtr model = biomorph::LoadModel("models/hand3.xml");
//   const mjModel* m = model.get();
//   biomorph::HandController controller(m, biomorph::ReadControllerSettings(m, "models/hand3.xml"));
//   mjData* d = mj_makeData(m);
//   mj_forward(m, d);
//   while (d->time < 3.5 && controller.Step(m, d)) {}   // mj_step1, Update, mj_step2; false: diverged
//
// The first Step attaches the controller to d (Reset: the reference starts at d's object pose).
//
// The object's reference is the one the settings choose (MakeObjectTrajectory in
// controller_settings.h): the element's minimum-jerk move or waypoints, or a C++ caller's own
// ObjectTrajectory given as settings.custom_trajectory; Reset starts it at the object's pose.
//
// Step is MuJoCo's two-phase step with the control law between the phases: mj_step1 computes
// positions, velocities and the plugin's forces at the present state; Update runs an update when
// one is due at d->time (settings.rate) and writes the motor commands into d->ctrl; mj_step2
// computes the accelerations with them and integrates. mj_step2 integrates with Euler (or the
// implicit integrators), never RK4, so the controller refuses an RK4 model. With delay = none and
// the worker, the worker evaluates half of the plugin's contacts during mj_step1
// (SetContactEvaluationRunner, plugin/mujoco/evaluation_runner.h): bitwise the same step.
//
// Command delay (settings.delay). With `none` the command computed from the state at t drives the
// motors from t on (the thesis's loop); the rest of the update's reference (J_c' q', the reference
// accelerations) then runs on a background thread beside its force-distribution factorisation
// (OverlappedUpdate; settings.worker = false: all on the calling thread, the same numbers). With
// `period` it drives them from the next update, t + 1/rate: the update of the state at t runs on a
// background thread while the physics steps on (CommandPipeline: the update's reference on the
// calling thread, beside the last update's force distribution; settings.worker = false runs it all
// on the calling thread with the same numbers), and it predicts the object's pose and the tendon
// lengths to t + 1/rate (control_update.h). report() then describes the update whose command was
// applied last. Either way the object's trajectory is evaluated on the calling thread.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "controller/mujoco/command_pipeline.h"
#include "controller/mujoco/control_inputs.h"
#include "controller/mujoco/control_update.h"
#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/overlapped_update.h"

namespace biomorph {

// MuJoCo's count of the non-finite states it has reset d from (mj_checkPos, mj_checkVel,
// mj_checkAcc): a step that raises it diverged.
int DivergenceResets(const mjData* d);

class HandController {
 public:
  // Validates the settings against the model (ControlUpdate's checks; an RK4 model is refused).
  // Throws ConfigError naming model_path (used in messages only), the element and the field.
  HandController(const mjModel* m, const ControllerSettings& settings, const std::string& model_path = "");
  ~HandController();
  HandController(const HandController&) = delete;
  HandController& operator=(const HandController&) = delete;

  // Starts the reference at d's object pose, clears the warm start and any pending update, and
  // schedules the first update at d->time. Update, UpdateNow and Step call it by themselves on
  // their first use and whenever d->time is earlier than at their last call (the data was reset),
  // so a controller always runs from the state it is stepped on; call it explicitly after
  // changing the state without moving time back.
  void Reset(const mjData* d);

  // One physics step with the controller: mj_step1(m, d), Update(m, d), mj_step2(m, d). Returns
  // false when the state diverged: MuJoCo then warns (mjWARN_BADQACC...) and resets d to the
  // model's initial state, and the controller stops — every later Step returns false and leaves d
  // alone — until Reset is called. A failed run never silently starts over.
  // Step is for a model of one hand: it steps the whole model. A model of several hands, each with
  // its controller, steps with StepHands (below).
  bool Step(const mjModel* m, mjData* d);
  bool diverged() const { return diverged_; }

  // Runs one control update if one is due at d->time and writes the motor commands into d->ctrl
  // (with delay = period: the previous update's). d must hold mj_step1's (or mj_forward's) results
  // for its present state. Returns true if it updated. Never writes a non-finite command. With
  // delay = none and the worker, the worker also prepares d's implicit step (PrepareImplicitStep,
  // plugin/mujoco/implicit_integration.h) beside the force distribution: mj_step2 then takes
  // bitwise the step it would have taken.
  bool Update(const mjModel* m, mjData* d);
  // Runs an update now, whatever the schedule, and writes its command into d->ctrl (with delay =
  // period on the calling thread alone: it still predicts to t + 1/rate, and a pending update is
  // dropped; with delay = none as Update does).
  // Call mj_forward(m, d) first: after a bare mj_step the forward results describe the state
  // before the last integration.
  void UpdateNow(const mjModel* m, mjData* d);

  // The last update's report (delay = period: of the update whose command was applied last).
  const ControlReport& report() const { return latency() > 0.0 ? published_ : update_->report(); }
  const ControllerSettings& settings() const { return update_->settings(); }
  // The update: its plant, its constants and its last results (J_c, distribution, fbar...). With
  // delay = period and the worker, an update may be running while the physics steps: read its
  // results after UpdateNow or Reset, not during a run (report() is always safe).
  const ControlUpdate& update() const { return *update_; }
  const Plant& plant() const { return update_->plant(); }
  double latency() const { return update_->latency(); }

 private:
  friend bool StepHands(const mjModel* m, mjData* d, const std::vector<HandController*>& controllers);
  void Apply(const ControlCommand& command, mjData* d) const;

  std::unique_ptr<ControlUpdate> update_;
  ControlInputs inputs_;       // delay = period: UpdateNow's inputs
  ControlCommand command_;
  std::unique_ptr<CommandPipeline> pipeline_;  // delay = period
  std::unique_ptr<OverlappedUpdate> overlapped_;  // delay = none
  ControlReport published_;    // delay = period: what report() shows
  double next_update_ = 0.0;
  bool reset_ = false;      // Reset has run
  bool diverged_ = false;   // a Step found a non-finite state (MuJoCo reset d)
  double last_time_ = 0.0;  // d->time at the last Update / UpdateNow / Reset
};

// One physics step of a model of several hands, each held by its own controller (a controller per
// object; control_update.h): mj_step1(m, d), every controller's Update(m, d) in the order given,
// mj_step2(m, d). Returns false when the state diverged: MuJoCo then resets d, every controller is
// marked diverged as HandController::Step marks its own, and StepHands returns false and leaves d
// alone while any of them is, until each is Reset. With one controller it takes HandController::
// Step's numbers (Step alone lets the worker help with mj_step1's contacts under delay = none).
bool StepHands(const mjModel* m, mjData* d, const std::vector<HandController*>& controllers);

}  // namespace biomorph
