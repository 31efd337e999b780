// The constrained contact-frame Jacobian J_c (s x nv) of a model's biomorph contacts, and the
// grasp-map blocks the controller needs (thesis 2.5.1, eqs. 2.13-2.22 in MuJoCo's coordinates).
//
// Row i of J_c maps qvel to one constrained component of the velocity of O relative to F at the
// contact's application point (linear) or of their relative angular velocity, in the contact frame
// C_f that the plugin reports (plugin/mujoco/plant.h). The plugin's contact wrench on O, f (the
// same components), enters the dynamics as J_c^T f, so G = J_c^T (eq. 2.21) and the components of
// fbar line up with the plugin's reported forces.
#pragma once

#include <vector>

#include <Eigen/Core>
#include <mujoco/mujoco.h>

#include "controller/mujoco/control_inputs.h"
#include "plugin/mujoco/contact_model.h"

namespace biomorph {

// The com-based spatial accelerations [alpha; a] at q'' = 0 and without gravity (6 nbody, MuJoCo's
// layout and reference points, world axes) of the bodies of `trees` (ascending tree ids): the
// velocity-product terms sum cdof_dot q' over the body's chain, the accumulation of mj_rne's forward
// pass. Reads cdof_dot (6 nv) and qvel (nv) of those trees' dofs (MuJoCo's mj_comVel computes
// cdof_dot). Other bodies' entries are not written: a static body's must be zero. No allocation.
void VelocityProductAccelerations(const mjModel* m, const mjtNum* cdof_dot, const mjtNum* qvel,
                                  const std::vector<int>& trees, mjtNum* cacc_bias);

class ContactJacobian {
 public:
  // Precomputes the row layout of `contacts` (in the plant's order) and the columns: column k is
  // the dof columns[k] (ascending; empty: every dof of m, column k dof k). Every dof that moves a
  // contact's body must be a column (std::invalid_argument otherwise). Allocates; Compute does not.
  ContactJacobian(const mjModel* m, std::vector<const ContactModel*> contacts, const std::vector<int>& columns = {});

  int rows() const { return rows_; }  // s
  int cols() const { return cols_; }  // n: the columns' count (nv when every dof is one)
  // First row of contact j and its number of rows (3 point, 4 rolling, 5 hinge).
  int row_offset(int j) const { return offset_[j]; }
  int row_count(int j) const { return count_[j]; }
  // Contact j's spin-moment row (component 5, always its last), or -1 for a point contact (free spin).
  int spin_row(int j) const { return component_[offset_[j] + count_[j] - 1] == 5 ? offset_[j] + count_[j] - 1 : -1; }
  // Component (0..5 of f_tx, f_ty, p_n, m_x, m_y, m_spin) of row i.
  int component(int i) const { return component_[i]; }

  // J_c (s x cols()) with contact j's frame X_W_C[j].X_W_C (origin: the application point), on d's kinematics:
  // what mj_jac forms for the two sides, from the com-based dof axes cdof and the subtree centres
  // of mass subtree_com (mj_kinematics and mj_comPos must have run for d's qpos), over each
  // contact's own dofs only.
  void Compute(const mjData* d, const std::vector<ContactInput>& frames, Eigen::Ref<Eigen::MatrixXd> Jc) const;
  // G = J_c^T (cols() x s) from the arrays themselves (cdof: 6 nv, subtree_com: 3 nbody, MuJoCo's
  // layout): the same entries as Compute's, transposed.
  void ComputeTransposed(const mjtNum* cdof, const mjtNum* subtree_com, const std::vector<ContactInput>& frames,
                         Eigen::Ref<Eigen::MatrixXd> G) const;
  // The same, writing only J_c's structural entries (each contact's rows over its own dofs, the
  // same entries at every state): G's other entries must be zero already, as ComputeTransposed or
  // an earlier UpdateTransposed leaves them. A G that another thread reads then keeps its
  // all-zero cache lines in that thread's cache from one update to the next.
  void UpdateTransposed(const mjtNum* cdof, const mjtNum* subtree_com, const std::vector<ContactInput>& frames,
                        Eigen::Ref<Eigen::MatrixXd> G) const;
  // v_c = J_c q' (s entries) without forming J_c: the velocities of each contact's two bodies at
  // its application point from MuJoCo's com-based body velocities cvel (mj_comVel must have run
  // for d's qpos and qvel), v_p = v_c + w x (p - c) with c the subtree centre of mass of the
  // body's root (MuJoCo's reference point of cvel), differenced O minus F and expressed in C_f.
  void Velocity(const mjData* d, const std::vector<ContactInput>& frames, Eigen::Ref<Eigen::VectorXd> v_c) const;
  // J_c' q' (s entries): the rate of v_c along the present motion at constant q', the bodies moving
  // by q' and the contact frames by their reported motion (ContactInput::v_WC, w_WC: the anchors
  // rolling at eta'). Per contact, with u = V_O(p) - V_F(p) (linear rows) or w_O - w_F (angular)
  // and V_X(p) = v_X + w_X x (p - c) X's velocity field at the frame's origin p,
  //   d/dt (R_W_C^T u) = R_W_C^T (u' - w_WC x u),   u' = A_O(p) - A_F(p) + (w_O - w_F) x p'
  // (angular: u' = alpha_O - alpha_F), A_X(p) = a_X + alpha_X x (p - c) from X's com-based
  // acceleration at q'' = 0, cacc_bias [alpha; a] (VelocityProductAccelerations). cvel (6 nbody)
  // and subtree_com (3 nbody): MuJoCo's, at the state (mj_comVel's and mj_comPos's), read for the
  // contacts' bodies and their roots only.
  void VelocityRate(const mjtNum* cvel, const mjtNum* subtree_com, const mjtNum* cacc_bias,
                    const std::vector<ContactInput>& frames, Eigen::Ref<Eigen::VectorXd> rate) const;

 private:
  // Calls store(i, column, value) for every structurally nonzero entry (i, column) of J_c.
  template <typename Store>
  void ForEachEntry(const mjtNum* cdof, const mjtNum* subtree_com, const std::vector<ContactInput>& frames,
                    Store store) const;

  // The com-based motion of contact j's side `side` (world axes): its body's angular part (the
  // first three of a 6-vector in cvel's layout, [w; v]) and its linear part moved from the root's
  // subtree centre of mass c to the point p, v + w x (p - c).
  struct SideMotion {
    Vec3 angular, linear;
  };
  SideMotion MotionAt(const mjtNum* subtree_com, const mjtNum* motion, size_t j, int side, const Vec3& p_WoP_W) const;
  // Contact j's constrained rows of out from its relative linear and angular parts in C.
  void SetRows(size_t j, const Vec3& linear_C, const Vec3& angular_C, Eigen::Ref<Eigen::VectorXd> out) const;

  std::vector<const ContactModel*> contacts_;
  int cols_ = 0, rows_ = 0;
  std::vector<int> root_;  // per contact and side (2 j + side): the root body of the side's body
  std::vector<int> offset_, count_, component_;
  std::vector<int> dofs_, dof_begin_;  // contact j's dofs: dofs_[dof_begin_[j] .. dof_begin_[j + 1])
  std::vector<int> column_;            // per entry of dofs_: its column
  std::vector<signed char> moves_;     // per entry of dofs_: bit s set when the dof moves side s
};

}  // namespace biomorph
