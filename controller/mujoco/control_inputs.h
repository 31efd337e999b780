// What one control update reads of the simulation, copied out of an mjData into plain arrays: the
// update (control_update.h) is a function of this struct, so it can run on another thread while
// the physics steps on (command_pipeline.h), and the copy is all the pipelined loop transfers.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "plugin/geometry/types.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {

// One biomorph contact as the plugin's last evaluation left it.
struct ContactInput {
  RigidTransform X_W_C = RigidTransform::Identity();  // the contact frame (origin: application point), world
  Vec5 eta = Vec5::Zero();      // contact coordinates (alpha_f, alpha_o, psi)
  int chart[2] = {0, 0};        // the atlas charts alpha_f and alpha_o are in (ContactView::chart)
  Vec5 eta_dot = Vec5::Zero();  // Montana's rates at the same state
  Vec3 v_WC = Vec3::Zero();     // the frame's origin velocity (m/s, world; ContactView::origin_velocity)
  Vec3 w_WC = Vec3::Zero();     // its axes' angular velocity (rad/s, world; ContactView::angular_velocity)
};

struct ControlInputs {
  double time = 0.0;        // s
  Eigen::VectorXd qpos;     // nq
  Eigen::VectorXd qvel;     // nv
  Eigen::VectorXd M;        // nC: the mass matrix in MuJoCo's sparse layout (d->M; mj_mulM multiplies by it)
  Eigen::VectorXd bias;     // nv: Coriolis, centrifugal and gravity forces (qfrc_bias)
  Eigen::VectorXd tendon_length;    // r: the plant's tendons in plant order (m)
  Eigen::VectorXd tendon_velocity;  // r (m/s)
  // nv x r: the tendons' generalized-force map -ten_J^T (thesis 2.26). Zero off the tendons' ten_J
  // patterns (model constants): Resize zeroes it and Capture writes only the patterns.
  Eigen::MatrixXd T;
  std::vector<ContactInput> contacts;  // the plant's contacts in plant order
  // MuJoCo's com-based dof axes (cdof, 6 nv) and subtree centres of mass (subtree_com, 3 nbody) at
  // this state: all that mj_jac reads, so the update's Jacobians at this state need no kinematics
  // pass of their own.
  Eigen::VectorXd cdof, subtree_com;

  // Sizes every member for m and plant (allocates; Capture then does not) and zeroes T.
  void Resize(const mjModel* m, const Plant& plant);
  // Copies d's state and forward results (after mj_step1 or mj_forward) and the plugin's contact
  // frames and coordinates. No allocation.
  void Capture(const mjModel* m, const mjData* d, const Plant& plant);
};

}  // namespace biomorph
