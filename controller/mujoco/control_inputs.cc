#include "controller/mujoco/control_inputs.h"

namespace biomorph {

void ControlInputs::Resize(const mjModel* m, const Plant& plant, const std::vector<int>& columns) {
  column_of_dof = internal::ColumnOfDof(m, columns);
  trees.clear();
  for (int k = 0; k < m->nv; ++k) {
    if (column_of_dof[k] >= 0 && (trees.empty() || trees.back() != m->dof_treeid[k])) trees.push_back(m->dof_treeid[k]);
  }
  qpos.setZero(m->nq);
  qvel.setZero(m->nv);
  M.setZero(m->nC);
  bias.setZero(m->nv);
  tendon_length.setZero(plant.num_tendons());
  tendon_velocity.setZero(plant.num_tendons());
  T.setZero(columns.empty() ? m->nv : static_cast<Eigen::Index>(columns.size()), plant.num_tendons());
  contacts.assign(plant.num_contacts(), ContactInput{});
  cdof.setZero(6 * m->nv);
  cdof_dot.setZero(6 * m->nv);
  subtree_com.setZero(3 * m->nbody);
  cvel.setZero(6 * m->nbody);
}

void ControlInputs::Capture(const mjModel* m, const mjData* d, const Plant& plant) {
  time = d->time;
  qpos = Eigen::Map<const Eigen::VectorXd>(d->qpos, m->nq);
  // A tree's dofs, its bodies and its rows of M are each one contiguous range (MuJoCo's order).
  for (const int tree : trees) {
    const int dof = m->tree_dofadr[tree], dofs = m->tree_dofnum[tree];
    const int body = m->tree_bodyadr[tree], bodies = m->tree_bodynum[tree];
    const int last = dof + dofs - 1;
    const int M_begin = m->M_rowadr[dof], M_end = m->M_rowadr[last] + m->M_rownnz[last];
    qvel.segment(dof, dofs) = Eigen::Map<const Eigen::VectorXd>(d->qvel + dof, dofs);
    bias.segment(dof, dofs) = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias + dof, dofs);
    M.segment(M_begin, M_end - M_begin) = Eigen::Map<const Eigen::VectorXd>(d->M + M_begin, M_end - M_begin);
    cdof.segment(6 * dof, 6 * dofs) = Eigen::Map<const Eigen::VectorXd>(d->cdof + 6 * dof, 6 * dofs);
    cdof_dot.segment(6 * dof, 6 * dofs) = Eigen::Map<const Eigen::VectorXd>(d->cdof_dot + 6 * dof, 6 * dofs);
    subtree_com.segment(3 * body, 3 * bodies) = Eigen::Map<const Eigen::VectorXd>(d->subtree_com + 3 * body, 3 * bodies);
    cvel.segment(6 * body, 6 * bodies) = Eigen::Map<const Eigen::VectorXd>(d->cvel + 6 * body, 6 * bodies);
  }
  // T on the tendons' patterns only (the rest stays zero): a T that another thread read keeps its
  // all-zero cache lines in that thread's cache (command_pipeline.h).
  for (int h = 0; h < plant.num_tendons(); ++h) {
    const int id = plant.tendon(d, h).constants->config.tendon;
    tendon_length(h) = d->ten_length[id];
    tendon_velocity(h) = d->ten_velocity[id];
    // -ten_J's row on the columns (a plant tendon's path touches only the columns' trees:
    // SelectHand, hand_selection.h).
    const int adr = m->ten_J_rowadr[id];
    for (int k = 0; k < m->ten_J_rownnz[id]; ++k) {
      const int row = column_of_dof[m->ten_J_colind[adr + k]];
      if (row >= 0) T(row, h) = 0.0 - d->ten_J[adr + k];
    }
  }
  for (int k = 0; k < plant.num_contacts(); ++k) {
    const ContactView c = plant.contact(d, k);
    contacts[k].X_W_C = c.X_W_C();
    contacts[k].eta = c.eta();
    contacts[k].chart[0] = c.chart(0);
    contacts[k].chart[1] = c.chart(1);
    contacts[k].eta_dot = c.eta_dot();
    contacts[k].v_WC = c.origin_velocity();
    contacts[k].w_WC = c.angular_velocity();
  }
}

namespace internal {

std::vector<int> ColumnOfDof(const mjModel* m, const std::vector<int>& columns) {
  std::vector<int> out(m->nv, -1);
  for (int k = 0; k < m->nv; ++k) out[k] = columns.empty() ? k : -1;
  for (size_t k = 0; k < columns.size(); ++k) out.at(columns[k]) = static_cast<int>(k);
  return out;
}

void MultiplyMassRows(const mjModel* m, const mjtNum* M, const std::vector<int>& rows, const mjtNum* vec,
                      mjtNum* res) {
  for (const int i : rows) {
    const int adr = m->M_rowadr[i], diagonal = m->M_rownnz[i] - 1;
    res[i] = M[adr + diagonal] * vec[i];
    for (int k = diagonal - 1; k >= 0; --k) {
      const int j = m->M_colind[adr + k];
      res[i] += M[adr + k] * vec[j];
      res[j] += M[adr + k] * vec[i];
    }
  }
}

}  // namespace internal
}  // namespace biomorph
