#include "controller/mujoco/contact_jacobian.h"

#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>

#include "plugin/physics/virtual_spring.h"

namespace biomorph {
namespace {

// The rate of a relative velocity u (world) seen in a frame that turns at w_WC (world): the
// components of d/dt (R_W_C^T u) = R_W_C^T (u' - w_WC x u), in C.
Vec3 RateInTurningFrame(const Eigen::Ref<const Mat3>& R_W_C, const Vec3& w_WC, const Vec3& u, const Vec3& u_dot) {
  return R_W_C.transpose() * (u_dot - w_WC.cross(u));
}

}  // namespace

void VelocityProductAccelerations(const mjModel* m, const mjtNum* cdof_dot, const mjtNum* qvel,
                                  const std::vector<int>& trees, mjtNum* cacc_bias) {
  for (const int tree : trees) {
    // A tree's bodies in MuJoCo's order, each after its parent; the root's parent is static (its
    // entry zero).
    for (int b = m->tree_bodyadr[tree]; b < m->tree_bodyadr[tree] + m->tree_bodynum[tree]; ++b) {
      mjtNum* a = cacc_bias + 6 * b;
      mju_copy(a, cacc_bias + 6 * m->body_parentid[b], 6);
      for (int k = m->body_dofadr[b]; k < m->body_dofadr[b] + m->body_dofnum[b]; ++k) {
        mju_addToScl(a, cdof_dot + 6 * k, qvel[k], 6);
      }
    }
  }
}

ContactJacobian::ContactJacobian(const mjModel* m, std::vector<const ContactModel*> contacts,
                                 const std::vector<int>& columns)
    : contacts_(std::move(contacts)), cols_(columns.empty() ? m->nv : static_cast<int>(columns.size())) {
  const std::vector<int> column_of_dof = internal::ColumnOfDof(m, columns);
  for (const ContactModel* contact : contacts_) {
    const Vec6 mask = ConstraintMask(contact->config.spring);
    offset_.push_back(rows_);
    int count = 0;
    for (int k = 0; k < 6; ++k) {
      if (mask(k) != 0.0) {
        component_.push_back(k);
        ++count;
      }
    }
    count_.push_back(count);
    for (int side = 0; side < 2; ++side) root_.push_back(m->body_rootid[contact->config.side[side].body]);
    rows_ += count;
    // The dofs that move either side: every dof of the bodies from each side up to the world (the
    // columns mj_jac fills), each with the sides it moves.
    std::vector<int> dofs;
    std::vector<int> moved(m->nv, 0);
    for (int side = 0; side < 2; ++side) {
      for (int b = contact->config.side[side].body; b > 0; b = m->body_parentid[b]) {
        for (int k = 0; k < m->body_dofnum[b]; ++k) {
          dofs.push_back(m->body_dofadr[b] + k);
          moved[m->body_dofadr[b] + k] |= 1 << side;
        }
      }
    }
    std::sort(dofs.begin(), dofs.end());
    dofs.erase(std::unique(dofs.begin(), dofs.end()), dofs.end());
    dof_begin_.push_back(static_cast<int>(dofs_.size()));
    dofs_.insert(dofs_.end(), dofs.begin(), dofs.end());
    for (const int dof : dofs) {
      moves_.push_back(static_cast<signed char>(moved[dof]));
      if (column_of_dof[dof] < 0) {
        throw std::invalid_argument("ContactJacobian: dof " + std::to_string(dof) + " moves contact " +
                                    contact->config.name + " but is not one of the columns");
      }
      column_.push_back(column_of_dof[dof]);
    }
  }
  dof_begin_.push_back(static_cast<int>(dofs_.size()));
}

void ContactJacobian::Compute(const mjData* d, const std::vector<ContactInput>& frames,
                              Eigen::Ref<Eigen::MatrixXd> Jc) const {
  Jc.setZero();
  ForEachEntry(d->cdof, d->subtree_com, frames, [&Jc](int i, int column, double value) { Jc(i, column) = value; });
}

void ContactJacobian::ComputeTransposed(const mjtNum* cdof, const mjtNum* subtree_com,
                                        const std::vector<ContactInput>& frames, Eigen::Ref<Eigen::MatrixXd> G) const {
  G.setZero();
  UpdateTransposed(cdof, subtree_com, frames, G);
}

void ContactJacobian::UpdateTransposed(const mjtNum* cdof, const mjtNum* subtree_com,
                                       const std::vector<ContactInput>& frames, Eigen::Ref<Eigen::MatrixXd> G) const {
  ForEachEntry(cdof, subtree_com, frames, [&G](int i, int column, double value) { G(column, i) = value; });
}

template <typename Store>
void ContactJacobian::ForEachEntry(const mjtNum* cdof_all, const mjtNum* subtree_com,
                                   const std::vector<ContactInput>& frames, Store store) const {
  for (size_t j = 0; j < contacts_.size(); ++j) {
    const Vec3& p = frames[j].X_W_C.translation();
    const auto R_W_C = frames[j].X_W_C.linear();  // columns: C_f's axes
    // What mj_jac forms per side, for the dofs of the side's chain only: the com-based dof axis
    // cdof = [w; v] gives the point velocity v + w x (p - c) (c: the subtree centre of mass of the
    // side's root) and the angular velocity w.
    Vec3 offset[2];
    for (int side = 0; side < 2; ++side) {
      const mjtNum* c = subtree_com + 3 * root_[2 * j + side];
      offset[side] = p - Vec3(c[0], c[1], c[2]);
    }
    // Row i: the contact-frame axis of component k against O's point (or angular) velocity
    // minus F's, over the dofs that move either side (the other columns stay zero).
    for (int a = dof_begin_[j]; a < dof_begin_[j + 1]; ++a) {
      const int dof = dofs_[a];
      const mjtNum* cdof = cdof_all + 6 * dof;
      const Vec3 w_dof(cdof[0], cdof[1], cdof[2]), v_dof(cdof[3], cdof[4], cdof[5]);
      Vec3 v = Vec3::Zero(), w = Vec3::Zero();
      for (int side = 0; side < 2; ++side) {
        if (!(moves_[a] & (1 << side))) continue;
        const double sign = side == 1 ? 1.0 : -1.0;
        v += sign * (v_dof + w_dof.cross(offset[side]));
        w += sign * w_dof;
      }
      for (int i = offset_[j]; i < offset_[j] + count_[j]; ++i) {
        const int k = component_[i];
        store(i, column_[a], k < 3 ? R_W_C.col(k).dot(v) : R_W_C.col(k - 3).dot(w));
      }
    }
  }
}

ContactJacobian::SideMotion ContactJacobian::MotionAt(const mjtNum* subtree_com, const mjtNum* motion, size_t j,
                                                      int side, const Vec3& p_WoP_W) const {
  const mjtNum* x = motion + 6 * contacts_[j]->config.side[side].body;
  const mjtNum* c = subtree_com + 3 * root_[2 * j + side];
  const Vec3 angular(x[0], x[1], x[2]);
  return {angular, Vec3(x[3], x[4], x[5]) + angular.cross(p_WoP_W - Vec3(c[0], c[1], c[2]))};
}

void ContactJacobian::SetRows(size_t j, const Vec3& linear_C, const Vec3& angular_C,
                              Eigen::Ref<Eigen::VectorXd> out) const {
  for (int i = offset_[j]; i < offset_[j] + count_[j]; ++i) {
    const int k = component_[i];
    out(i) = k < 3 ? linear_C(k) : angular_C(k - 3);
  }
}

void ContactJacobian::Velocity(const mjData* d, const std::vector<ContactInput>& frames,
                               Eigen::Ref<Eigen::VectorXd> v_c) const {
  for (size_t j = 0; j < contacts_.size(); ++j) {
    const Vec3& p_WoCo_W = frames[j].X_W_C.translation();
    const auto R_W_C = frames[j].X_W_C.linear();
    // Each side's velocity of its point at p and its angular velocity (world).
    const SideMotion f = MotionAt(d->subtree_com, d->cvel, j, 0, p_WoCo_W);
    const SideMotion o = MotionAt(d->subtree_com, d->cvel, j, 1, p_WoCo_W);
    SetRows(j, R_W_C.transpose() * (o.linear - f.linear), R_W_C.transpose() * (o.angular - f.angular), v_c);
  }
}

void ContactJacobian::VelocityRate(const mjtNum* cvel, const mjtNum* subtree_com, const mjtNum* cacc_bias,
                                   const std::vector<ContactInput>& frames, Eigen::Ref<Eigen::VectorXd> rate) const {
  for (size_t j = 0; j < contacts_.size(); ++j) {
    const Vec3& p_WoCo_W = frames[j].X_W_C.translation();
    const auto R_W_C = frames[j].X_W_C.linear();
    const Vec3& v_WC = frames[j].v_WC;  // p'
    Vec3 v_W[2], w_W[2], a_W[2], alpha_W[2];  // each side's V(p), w, V(p)'s rate along p', alpha
    for (int side = 0; side < 2; ++side) {
      const SideMotion velocity = MotionAt(subtree_com, cvel, j, side, p_WoCo_W);
      const SideMotion acceleration = MotionAt(subtree_com, cacc_bias, j, side, p_WoCo_W);  // A(p) at q'' = 0
      w_W[side] = velocity.angular;
      v_W[side] = velocity.linear;
      alpha_W[side] = acceleration.angular;
      a_W[side] = acceleration.linear + w_W[side].cross(v_WC);
    }
    const Vec3& w_WC = frames[j].w_WC;
    SetRows(j, RateInTurningFrame(R_W_C, w_WC, v_W[1] - v_W[0], a_W[1] - a_W[0]),
            RateInTurningFrame(R_W_C, w_WC, w_W[1] - w_W[0], alpha_W[1] - alpha_W[0]), rate);
  }
}

}  // namespace biomorph
