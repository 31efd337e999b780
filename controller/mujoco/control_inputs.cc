#include "controller/mujoco/control_inputs.h"

#include "plugin/mujoco/tendon_plugin.h"

namespace biomorph {

void ControlInputs::Resize(const mjModel* m, const Plant& plant) {
  qpos.resize(m->nq);
  qvel.resize(m->nv);
  M.resize(m->nC);
  bias.resize(m->nv);
  tendon_length.resize(plant.num_tendons());
  tendon_velocity.resize(plant.num_tendons());
  T.setZero(m->nv, plant.num_tendons());
  contacts.resize(plant.num_contacts());
  cdof.resize(6 * m->nv);
  subtree_com.resize(3 * m->nbody);
}

void ControlInputs::Capture(const mjModel* m, const mjData* d, const Plant& plant) {
  time = d->time;
  qpos = Eigen::Map<const Eigen::VectorXd>(d->qpos, m->nq);
  qvel = Eigen::Map<const Eigen::VectorXd>(d->qvel, m->nv);
  M = Eigen::Map<const Eigen::VectorXd>(d->M, m->nC);
  bias = Eigen::Map<const Eigen::VectorXd>(d->qfrc_bias, m->nv);
  cdof = Eigen::Map<const Eigen::VectorXd>(d->cdof, 6 * m->nv);
  subtree_com = Eigen::Map<const Eigen::VectorXd>(d->subtree_com, 3 * m->nbody);
  // T on the tendons' patterns only (the rest stays zero): a T that another thread read keeps its
  // all-zero cache lines in that thread's cache (command_pipeline.h).
  for (int h = 0; h < plant.num_tendons(); ++h) {
    const int id = plant.tendon(d, h).constants->config.tendon;
    tendon_length(h) = d->ten_length[id];
    tendon_velocity(h) = d->ten_velocity[id];
    SetTendonRow(m, d, id, -1.0, T.col(h).data());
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

}  // namespace biomorph
