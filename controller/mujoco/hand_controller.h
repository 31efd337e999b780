// The thesis's controller (chapter 3, Fig. 3.2) on a MuJoCo model with the biomorph plugin:
//   state -> computed-torque wrench FB (eq. 3.17) -> K-weighted particular solution + internal
//   forces fbar = fbar_p + E y (eq. 2.48) -> y* by the barrier optimizer (eqs. 3.25-3.36) ->
//   tendon tensions -> motor displacements through the tendon elasticity (eq. 2.31).
//
// Reference (eqs. 3.10-3.16): the object follows ObjectTrajectory; the hand follows the rolling
// constraints. With A = J_c = [A_h A_o] (hand and object columns), a motion that keeps every
// constrained relative velocity at zero has A_h q_h' = -A_o q_o' (the hand Jacobian A_h must be
// square: soft-finger fingertips on 4-DoF fingers), and differentiating once more
//   q_h'' = -A_h^-1 (A_o q_o'' + J_c' q').
// The object's desired acceleration is the computed-torque law on its pose error,
//   q_o'' = q_o^r'' - Kv (q_o' - q_o^r') - Kp (q_o (-) q_o^r),
// the hand's follows from the constraint, and FB = M q'' + bias (MuJoCo's mass matrix and
// qfrc_bias: Coriolis, centrifugal and gravity). J_c' q' is a finite difference of J_c along the
// motion (bodies and contact coordinates advanced together) on a scratch mjData.
//
// Command delay (settings.delay). With `none` the command computed from the state at t drives
// the motors from t on. With `period` it drives them from the next update, t + 1/rate: Update
// copies the state and the forward results the update reads (com positions, dof axes, mass
// matrix, bias forces, tendon lengths, velocities and Jacobians, the plugin's state) into its own
// mjData and computes the update there (on a background thread when settings.worker, overlapping
// the physics steps of the period) while the previous update's command is applied. To make up for the latency the update predicts the object's pose error to
// t + 1/rate (p + tau v, R exp(tau w), the reference at t + tau) and commands the motors for the
// tendon lengths L + tau J_t q'_r (tau = 1/rate; q'_r the reference velocities at t + tau, the
// hand's from the rolling constraints). The results do not depend on the thread: worker =
// false gives the same numbers on the calling thread. report() then describes the update whose
// command was applied last.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "controller/distribution/force_distribution.h"
#include "controller/linalg/block_diagonal_lu.h"
#include "controller/mujoco/background_worker.h"
#include "controller/mujoco/contact_jacobian.h"
#include "controller/mujoco/controller_settings.h"
#include "controller/optimizer/barrier_optimizer.h"
#include "controller/optimizer/barrier_problem.h"
#include "controller/trajectory/object_trajectory.h"
#include "plugin/mujoco/instance.h"

namespace biomorph {

// What one control update produced (valid after the first update).
struct ControlReport {
  double time = 0.0;
  int updates = 0;
  ObjectReference reference;
  double position_error = 0.0;     // |p - p_r| (m)
  double orientation_error = 0.0;  // angle of R_r^T R (rad)
  int internal_dimension = 0;      // dim E
  int iterations = 0;              // optimizer Newton steps
  BarrierStatus optimizer_status = BarrierStatus::kConverged;
  double commanded_margin = 0.0;   // smallest margin of the commanded fbar (N)
  BarrierConstraintId worst;       // where
  int clamped_motors = 0;          // motor commands clipped to their ctrlrange
  bool ok = true;                  // false: the update failed (see message); ctrl was left alone
  std::string message;             // the last warning or failure, empty if none
};

class HandController {
 public:
  // Validates the settings against the model (object body, square hand Jacobian, motorised
  // tendons with positive stiffness). Throws ConfigError naming the model file and field.
  HandController(const mjModel* m, const PluginInstance& plugin, const ControllerSettings& settings);
  ~HandController();
  HandController(const HandController&) = delete;
  HandController& operator=(const HandController&) = delete;

  // Starts the reference at d's object pose and schedules the first update at d->time.
  void Reset(const mjData* d);

  // Runs one control update if one is due at d->time (the rate in the settings); writes the motor
  // commands into d->ctrl (with delay = period: the previous update's). Returns true if it
  // updated. Never writes a non-finite command.
  bool Update(const mjModel* m, mjData* d);
  // Runs an update now, whatever the schedule, on the calling thread, and writes its command into
  // d->ctrl (with delay = period it still predicts to t + 1/rate). It reads d's mass matrix, bias
  // forces, Jacobians and the plugin's contact frames as mj_forward (or mjcb_control inside
  // mj_step) leaves them: after a bare mj_step those describe the state before the last
  // integration, so call mj_forward(m, d) first (driving the update from a stale state
  // destabilises the loop). With delay = period it first waits for a pending update and drops it.
  void UpdateNow(const mjModel* m, mjData* d);

  // The last update's report (delay = period: of the update whose command was applied last).
  const ControlReport& report() const { return latency_ > 0.0 ? published_ : report_; }
  const ControllerSettings& settings() const { return settings_; }
  const ContactJacobian& contact_jacobian() const { return jacobian_; }
  // The accessors below describe the last update computed. With delay = period and the worker,
  // that update may be running on the worker while the physics steps: read them after UpdateNow (or
  // Reset), not during a run (report() is always safe).
  const ForceDistribution& distribution() const { return distribution_; }
  // The commanded contact forces and tensions of the last update, fbar = fbar_p + E y*.
  const Eigen::VectorXd& commanded() const { return fbar_; }
  const Eigen::VectorXd& particular() const { return fbar_p_; }
  const Eigen::VectorXd& internal_coefficients() const { return y_; }
  const Eigen::VectorXd& generalized_force() const { return FB_; }
  int object_body() const { return object_body_; }
  int object_dof() const { return object_dof_; }
  // Tendon index h's motor actuator (or -1).
  int motor_of(int h) const { return motor_[h]; }
  // The factorisation of the hand Jacobian A_h (eq. 3.12) and its blocks (one per finger).
  const BlockDiagonalLU& hand_jacobian_factor() const { return lu_h_; }
  // The time from an update's state to its command taking effect: 0 or 1/rate (settings.delay).
  double latency() const { return latency_; }

 private:
  // The update itself (the thesis's loop) on d; the report goes to report_.
  void Compute(const mjModel* m, mjData* d);
  // delay = period: the pending update's command into d->ctrl and its report into published_.
  void CollectPending(mjData* d);
  bool ComputeReferenceAccelerations(const mjModel* m, const mjData* d);  // false: A_h singular
  void ComputeJdotQdot(const mjModel* m, const mjData* d);
  void FillBarrierProblem();
  void CommandMotors(const mjModel* m, mjData* d);

  const PluginInstance* plugin_;
  ControllerSettings settings_;
  std::unique_ptr<ObjectTrajectory> trajectory_;
  int nv_, s_, r_, q_;
  int object_body_ = -1, object_joint_ = -1, object_dof_ = -1, object_qpos_ = -1;
  std::vector<int> hand_dofs_;   // every dof but the object's, in order
  std::vector<int> motor_;       // tendon -> actuator id or -1
  std::vector<int> motor_row_;   // tendon -> row of Gamma or -1
  double next_update_ = 0.0;

  ContactJacobian jacobian_;
  ForceDistribution distribution_;
  BarrierProblem problem_;
  BarrierOptimizer optimizer_;
  mjData* scratch_ = nullptr;
  // delay = period: the state the pending update works on, and whether one is pending.
  const mjModel* model_ = nullptr;
  mjData* snapshot_ = nullptr;
  bool pending_ = false;
  double latency_ = 0.0;
  std::unique_ptr<BackgroundWorker> worker_;

  Eigen::MatrixXd M_, Jc_, Jc2_, A_h_, A_o_, G_, T_, K_, Kt_, Gamma_;
  Eigen::VectorXd bias_, qvel_, Jdot_qdot_, qacc_, qacc_o_, rhs_, qacc_h_, qvel_ref_, qvel_ref_h_, FB_, fbar_p_, fbar_, y_;
  BlockDiagonalLU lu_h_ = BlockDiagonalLU::Dense(0);  // A_h, one block per finger
  ControlReport report_;     // written by Compute
  ControlReport published_;  // what report() shows
};

}  // namespace biomorph
