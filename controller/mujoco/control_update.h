// One update of the thesis's controller (chapter 3, Fig. 3.2), as a function of ControlInputs:
//   state -> computed-torque wrench FB (eq. 3.17) -> K-weighted particular solution + internal
//   forces fbar = fbar_p + E y (eq. 2.48) -> y* by the barrier optimizer (eqs. 3.25-3.36) ->
//   tendon tensions -> motor displacements through the tendon elasticity (eq. 2.31).
//
// Reference (eqs. 3.10-3.16): the object follows the ObjectTrajectory the settings choose
// (MakeObjectTrajectory: the minimum-jerk move, the waypoints, or the caller's own; started by
// Reset at the object's pose); the hand follows the rolling constraints. With A = J_c = [A_h A_o]
// (hand and object columns), a motion that keeps every constrained relative velocity at zero has
// A_h q_h' = -A_o q_o' (the hand Jacobian A_h must be square: soft-finger fingertips on 4-DoF
// fingers), and differentiating once more
//   q_h'' = -A_h^-1 (A_o q_o'' + J_c' q').
// The object's desired acceleration is the computed-torque law on its pose error,
//   q_o'' = q_o^r'' - Kv (q_o' - q_o^r') - Kp (q_o (-) q_o^r),
// the hand's follows from the constraint, and FB = M q'' + bias (MuJoCo's mass matrix and
// qfrc_bias). J_c' q' is the rate of J_c q' along the motion at constant q' in closed form
// (ContactJacobian::VelocityRate): the bodies' velocity-product accelerations and the contact
// frames' motion, which the plugin reports (the anchors rolling at eta').
//
// Latency (settings.delay = period): the command computed from the inputs at t takes effect at
// t + tau, tau = 1/rate. The update then predicts the object's pose error to t + tau
// (p + tau v, R exp(tau w), the reference at t + tau) and commands the motors for the tendon
// lengths L + tau J_t q'_r (q'_r the reference velocities at t + tau, the hand's from the rolling
// constraints).
//
// The force distribution gets the object's six coordinates as the hub of its normal equations
// (ForceDistributionOptions::hub_coordinates): the fingers couple only through the object, and a
// block-arrow Cholesky eliminates them into it.
//
// The update keeps state between calls: the reference trajectory (started by Reset) and the
// optimizer's warm start (the last internal forces E y, projected onto each update's E). It reads
// only its ControlInputs and the model (its scratch mjData holds the plugin instances whose
// constants it keeps), so it may run on any thread; its two stages (Reference,
// Distribute) each on one thread at a time, and one update's Reference beside the previous
// update's Distribute (CommandPipeline), or within one update the rest of the reference beside the
// factorisation (EndReference beside Factor, OverlappedUpdate).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "controller/distribution/force_distribution.h"
#include "controller/linalg/block_diagonal_lu.h"
#include "controller/mujoco/contact_jacobian.h"
#include "controller/mujoco/control_inputs.h"
#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_selection.h"
#include "controller/optimizer/barrier_optimizer.h"
#include "controller/optimizer/barrier_problem.h"
#include "controller/optimizer/warm_start.h"
#include "controller/trajectory/object_trajectory.h"
#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {

// The capacity reserved for ControlReport::message, so that an update's message never allocates.
inline constexpr size_t kReportMessageCapacity = 256;

// Why an update warned or failed (ControlReport::issue); kNone for a clean update.
enum class ControlIssue {
  kNone,
  kInfeasible,      // ok, but the best effort violates a bound (ControlReport::worst, commanded_margin)
  kSingularHand,    // failed: A_h singular, or Gbar = [G T] rank deficient (a motion nothing resists)
  kDistribution,    // failed: the force distribution rejected its inputs (not positive definite...)
  kNonFinite,       // failed: a non-finite force request or J_c' q'
};
const char* ToString(ControlIssue issue);

// What one control update produced (valid after the first update).
struct ControlReport {
  double time = 0.0;
  int updates = 0;                 // completed updates since reset (a failed one is not counted)
  int attempts = 0;                // updates run since reset, failed ones included
  ObjectReference reference;
  double position_error = 0.0;     // |p - p_r| (m)
  double orientation_error = 0.0;  // angle of R_r^T R (rad)
  int internal_dimension = 0;      // dim E
  int iterations = 0;              // optimizer Newton steps
  BarrierStatus optimizer_status = BarrierStatus::kConverged;
  double commanded_margin = 0.0;   // smallest margin of the commanded fbar (N)
  BarrierConstraintId worst;       // where
  int clamped_motors = 0;          // motor commands clipped to their ctrlrange
  bool ok = true;                  // false: the update failed (see message); motors left alone
  ControlIssue issue = ControlIssue::kNone;
  std::string message;             // the last warning or failure, empty if none
};

// The motor displacements an update commands: motor(h) for tendon h (plant order); NaN where the
// tendon has no motor or the update failed (the motor then keeps its command).
struct ControlCommand {
  Eigen::VectorXd motor;
};

// The reference's results for one update: what its first stage (ControlUpdate::Reference) hands to
// its second (Distribute), whose first part (ReferenceDynamics) adds FB and qvel_ref. Sized by
// ControlUpdate::MakeReferenceResult; the stages never reallocate it.
struct ReferenceResult {
  // n x s: G = J_c^T at the inputs' state (eq. 2.32), on the hand's columns (ControlUpdate::columns()). Zero off J_c's pattern (MakeReferenceResult
  // zeroes it and the reference writes only the pattern).
  Eigen::MatrixXd G;
  // The object's reference the accelerations aim at (at t + tau with a latency, else at t) and the
  // pose error against it (the pose predicted to t + tau with a latency): position (m), rotation
  // vector (rad, object frame).
  ObjectReference target;
  Vec3 e_p = Vec3::Zero(), e_w = Vec3::Zero();
  Eigen::VectorXd Jdot_qdot;  // s: J_c' q' at the inputs' state
  Eigen::VectorXd FB;        // n: the computed-torque generalized force FB = M q'' + bias (eq. 3.17)
  Eigen::VectorXd qvel_ref;  // n: the reference velocities at t + tau (with a latency; else zeros)
  // time, reference, position_error, orientation_error; ok, issue and message when the stage failed
  // (the counters and the distribution's fields are Distribute's).
  ControlReport report;
};

class ControlUpdate {
 public:
  // Validates the settings against the model (object body, square hand Jacobian, motorised
  // tendons with positive stiffness). Throws ConfigError naming the model file and field.
  // The hand is the one holding the object (SelectHand, hand_selection.h): the update's plant,
  // columns, contacts and tendons are its own, and any other moving body is left alone.
  ControlUpdate(const mjModel* m, const ControllerSettings& settings, const std::string& model_path);
  ControlUpdate(const ControlUpdate&) = delete;
  ControlUpdate& operator=(const ControlUpdate&) = delete;

  // Starts the reference at the object pose in qpos and clears the warm start.
  void Reset(const Eigen::VectorXd& qpos);

  // One update from `in`; writes the command and the report. No allocation, no exception.
  // Compute = Reference into the update's own ReferenceResult, then Distribute from it.
  void Compute(const ControlInputs& in, ControlCommand* command);
  // The update in parts, on ReferenceResult (the reference's results, one per update in flight):
  //   BeginReference       the object's reference and pose error, G = J_c^T (eq. 2.32);
  //   ReferenceKinematics  J_c' q' (the velocity-product terms);
  //   ReferenceDynamics    the reference accelerations (eqs. 3.10-3.16) and FB (eq. 3.17);
  //                        nothing when the kinematics failed;
  //   Factor               the force distribution's Update from ref.G and in.T;
  //   Finish               the particular solution, the optimizer and the motor commands (nothing
  //                        but the report's failure when the reference failed).
  // Each part touches its own members only (the trajectory: BeginReference's; the velocity-product
  // accelerations: ReferenceKinematics's; the hand Jacobian's factor and M q'':
  // ReferenceDynamics's; the distribution: Factor's; the optimizer and the report: Finish's) and
  // reads what the earlier parts wrote into the ReferenceResult, so parts of different updates, or
  // Factor beside ReferenceKinematics and ReferenceDynamics of the same update, may run on two
  // threads at once, each part on one thread at a time. The numbers are those of Compute.
  //
  // The pipelined loop's two stages (CommandPipeline): Reference = BeginReference,
  // ReferenceKinematics on the calling thread, beside the previous update's Distribute =
  // ReferenceDynamics, Factor, Finish on the worker. The instantaneous loop's (OverlappedUpdate):
  // BeginReference, then EndReference = ReferenceKinematics, ReferenceDynamics on the worker beside
  // Factor, then Finish. The distribution is factored even when the reference fails. A caller's
  // trajectory runs where BeginReference does.
  void Reference(const ControlInputs& in, ReferenceResult* out);
  void Distribute(const ControlInputs& in, ReferenceResult* ref, ControlCommand* command);
  void BeginReference(const ControlInputs& in, ReferenceResult* out);
  void ReferenceKinematics(const ControlInputs& in, ReferenceResult* out);
  void ReferenceDynamics(const ControlInputs& in, ReferenceResult* out);
  void EndReference(const ControlInputs& in, ReferenceResult* out);
  void Factor(const ControlInputs& in, const ReferenceResult& ref);
  void Finish(const ControlInputs& in, const ReferenceResult& ref, ControlCommand* command);
  ReferenceResult MakeReferenceResult() const;  // allocates

  const ControlReport& report() const { return report_; }
  // The hand's plant: its contacts and tendons (Plant::Subset of the model's), in plant order;
  // ControlCommand::motor, commanded() and the report's indices follow it.
  const Plant& plant() const { return plant_; }
  // The hand's dofs, ascending: column k of J_c, row k of G, T and FB is dof columns()[k]. Every
  // dof of the model when the model is one hand and its object.
  const std::vector<int>& columns() const { return hand_.dofs; }
  // The moving bodies that are not the hand's, as the subject of a sentence ("" none; HandSelection).
  const std::string& bodies_left_out() const { return hand_.left_out; }
  const ControllerSettings& settings() const { return settings_; }
  const ContactJacobian& contact_jacobian() const { return jacobian_; }
  const ForceDistribution& distribution() const { return distribution_; }
  // The commanded contact forces and tensions of the last update, fbar = fbar_p + E y*.
  const Eigen::VectorXd& commanded() const { return fbar_; }
  const Eigen::VectorXd& particular() const { return fbar_p_; }
  const Eigen::VectorXd& internal_coefficients() const { return y_; }
  const Eigen::VectorXd& generalized_force() const { return last_reference_->FB; }
  // The last update's constrained contact Jacobian J_c (s x n, on columns()), transposed from its G when called
  // (the update itself works on G).
  const Eigen::MatrixXd& Jc() const;
  // The last update's J_c' q' (s).
  const Eigen::VectorXd& Jdot_qdot() const { return last_reference_->Jdot_qdot; }
  int object_body() const { return object_body_; }
  int object_dof() const { return object_dof_; }        // its first dof (MuJoCo's index)
  int object_column() const { return object_column_; }  // that dof's column
  int motor_of(int h) const { return motor_[h]; }  // tendon h's motor actuator, or -1
  const BlockDiagonalLU& hand_jacobian_factor() const { return lu_h_; }
  double latency() const { return latency_; }
  // The plant's constants (the scratch data's plugin instances).
  const ContactModel& contact(int j) const { return *contacts_[j]; }
  const TendonModel& tendon(int h) const { return *tendons_[h]; }

 private:
  // J_c' q' into out->Jdot_qdot (false: not finite, from a non-finite state).
  bool ComputeJdotQdot(const ControlInputs& in, ReferenceResult* out);
  // From out's target and pose error (BeginReference's); false: A_h singular.
  bool ComputeReferenceAccelerations(const ControlInputs& in, ReferenceResult* out);
  void FillBarrierProblem();
  void CommandMotors(const ControlInputs& in, const Eigen::VectorXd& qvel_ref, ControlCommand* command);
  void Fail(ControlIssue issue, const char* message, ControlCommand* command);

  const mjModel* m_;
  DataPtr scratch_;       // its plugin instances hold the constants below
  int object_body_;       // the object, a free body
  HandSelection hand_;    // the hand holding it
  Plant plant_;           // the hand's contacts and tendons
  std::vector<const ContactModel*> contacts_;
  std::vector<const TendonModel*> tendons_;
  ControllerSettings settings_;
  std::unique_ptr<ObjectTrajectory> trajectory_;
  int n_, s_, r_, q_;  // n: the hand's dofs (the columns), s: J_c's rows, r: tendons, q: motors
  int object_joint_ = -1, object_dof_ = -1, object_qpos_ = -1, object_column_ = -1;
  std::vector<int> hand_dofs_;     // the columns' dofs but the object's, ascending (MuJoCo's indices)
  std::vector<int> hand_columns_;  // their columns
  std::vector<int> motor_;       // tendon -> actuator id or -1
  double latency_ = 0.0;

  ContactJacobian jacobian_;
  ForceDistribution distribution_;
  BarrierProblem problem_;
  BarrierOptimizer optimizer_;
  Eigen::VectorXd cacc_bias_;  // 6 nbody: the hand's bodies' velocity-product accelerations (J_c' q'; ReferenceKinematics's)

  // ReferenceDynamics's workspace.
  mutable Eigen::MatrixXd Jc_;  // Jc()'s
  Eigen::VectorXd qacc_;   // nv: q'' on the hand's dofs, zero on the others'
  Eigen::VectorXd Mqacc_;  // nv: M q''
  Eigen::VectorXd qacc_o_, rhs_, qacc_h_, qvel_ref_h_;
  // Distribute's constants and workspace.
  Eigen::MatrixXd K_, Kt_, Gamma_;
  Eigen::VectorXd fbar_p_, fbar_, y_;
  // E y of the last updates (s + r each): the next one's warm start, by extrapolation.
  InternalForceHistory internal_history_;
  Eigen::VectorXd internal_;  // s + r workspace: the extrapolated start, then this update's E y
  BlockDiagonalLU lu_h_ = BlockDiagonalLU::Dense(0);  // A_h, one block per finger (ReferenceDynamics's)
  ControlReport report_;
  DistributionStatus factor_status_;  // the last Factor's
  ReferenceResult result_;                        // Compute's
  const ReferenceResult* last_reference_ = &result_;  // the last Distribute's (generalized_force)
};

}  // namespace biomorph
