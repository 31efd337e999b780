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

// The arrays indexed by dof or by body are the model's whole size, but Capture fills only the
// entries of the kinematic trees that hold the columns (the hand's: its bodies and dofs); the
// others stay zero from Resize. So a capture costs what the hand does, however many other hands
// the model holds.
struct ControlInputs {
  double time = 0.0;        // s
  Eigen::VectorXd qpos;     // nq (all of it)
  Eigen::VectorXd qvel;     // nv
  Eigen::VectorXd M;        // nC: the mass matrix in MuJoCo's sparse layout (d->M), the trees' rows
  Eigen::VectorXd bias;     // nv: Coriolis, centrifugal and gravity forces (qfrc_bias)
  Eigen::VectorXd tendon_length;    // r: the plant's tendons in plant order (m)
  Eigen::VectorXd tendon_velocity;  // r (m/s)
  // n x r: the tendons' generalized-force map -ten_J^T (thesis 2.26) on the columns Resize was
  // given (row k: dof columns[k]; every dof when none were). Zero off the tendons' ten_J patterns
  // (model constants): Resize zeroes it and Capture writes only the patterns.
  Eigen::MatrixXd T;
  std::vector<ContactInput> contacts;  // the plant's contacts in plant order
  // MuJoCo's com-based dof axes (cdof, 6 nv) and subtree centres of mass (subtree_com, 3 nbody) at
  // this state: all that mj_jac reads, so the update's Jacobians at this state need no kinematics
  // pass of their own. And MuJoCo's com-based body velocities (cvel, 6 nbody) and the dof axes'
  // rates (cdof_dot, 6 nv), from its mj_comVel in mj_step1 or mj_forward: the velocity-product
  // terms of J_c' q' need no velocity pass of their own either.
  Eigen::VectorXd cdof, subtree_com, cvel, cdof_dot;

  // Sizes every member for m and plant, T's rows for the dofs `columns` (ascending; empty: every
  // dof), and zeroes every member. Allocates; Capture then does not.
  void Resize(const mjModel* m, const Plant& plant, const std::vector<int>& columns = {});
  // Copies d's state and forward results (after mj_step1 or mj_forward) on the trees, and the
  // plugin's contact frames and coordinates. No allocation.
  void Capture(const mjModel* m, const mjData* d, const Plant& plant);

  std::vector<int> column_of_dof;  // nv: T's row of each dof, -1 off the columns (Resize's)
  std::vector<int> trees;          // the kinematic trees of the columns' dofs, ascending (Resize's)
};

namespace internal {

// The column of each of m's nv dofs among `columns` (ascending dofs; column k is dof columns[k]),
// -1 for a dof that is none; with no columns, every dof, dof k column k.
std::vector<int> ColumnOfDof(const mjModel* m, const std::vector<int>& columns);

// res = M vec on `rows` (ascending, whole kinematic trees: M couples no dof to another tree), M in
// MuJoCo's sparse lower-triangular layout (ControlInputs::M, with m's M_rowadr, M_rownnz and
// M_colind). Each entry takes the products and sums of MuJoCo's mj_mulM in its order, so it is
// bitwise mj_mulM's; the other entries of res are not written. No allocation.
void MultiplyMassRows(const mjModel* m, const mjtNum* M, const std::vector<int>& rows, const mjtNum* vec, mjtNum* res);

}  // namespace internal
}  // namespace biomorph
