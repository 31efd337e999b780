#include "plugin/mujoco/tendon_plugin.h"

#include <algorithm>
#include <cmath>

#include "plugin/physics/elastic_tendon.h"

namespace biomorph {

TendonPlugin::TendonPlugin(const mjModel* m, int instance) : model_(BuildTendonModel(m, instance)) {
  if (ReadIntegration(m, instance) != Integration::kExplicit) implicit_element_ = MakeTendonElement(m, model_);
}

double MotorDisplacement(const mjModel* m, const mjData* d, const TendonConfig& config) {
  const int motor = config.motor;
  if (motor < 0) return 0.0;
  double q = d->ctrl[config.motor_ctrl];
  if (!(m->opt.disableflags & mjDSBL_CLAMPCTRL) && m->actuator_ctrllimited[motor]) {
    q = std::clamp(q, m->actuator_ctrlrange[2 * motor], m->actuator_ctrlrange[2 * motor + 1]);
  }
  return std::isfinite(q) ? q : 0.0;
}

void AddTendonRow(const mjModel* m, const mjData* d, int tendon, double scale, mjtNum* out) {
  const int adr = m->ten_J_rowadr[tendon];
  for (int k = 0; k < m->ten_J_rownnz[tendon]; ++k) out[m->ten_J_colind[adr + k]] += scale * d->ten_J[adr + k];
}

void SetTendonRow(const mjModel* m, const mjData* d, int tendon, double scale, mjtNum* out) {
  const int adr = m->ten_J_rowadr[tendon];
  for (int k = 0; k < m->ten_J_rownnz[tendon]; ++k) out[m->ten_J_colind[adr + k]] = 0.0 + scale * d->ten_J[adr + k];
}

void TendonPlugin::Compute(const mjModel* m, mjData* d) {
  const int id = model_.config.tendon;
  const double q = MotorDisplacement(m, d, model_.config);
  const ElasticTendonResult r = EvaluateElasticTendon(model_.law, d->ten_length[id], d->ten_velocity[id], q);
  outputs_.length = d->ten_length[id];
  outputs_.stretch = r.stretch;
  outputs_.tension = r.tension;
  outputs_.energy = r.energy;
  // Generalized force of the tension: -ten_J^T t (eq. 2.26 with T = -ten_J^T).
  if (r.tension > 0.0 && std::isfinite(r.tension)) AddTendonRow(m, d, id, -r.tension, d->qfrc_passive);
  LinearizeTendon(m, d, model_, outputs_, &implicit_element_);
  if (integrator_) integrator_->Latch(m, d);
}

}  // namespace biomorph
