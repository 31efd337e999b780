// One biomorph.tendon instance: the tension-only elastic law (thesis 2.5.2) on a MuJoCo spatial
// tendon, the instance's namesake. MuJoCo calls it as a passive-force plugin: Compute reads the
// tendon's length and velocity (mj_tendon has run) and its motor's control, and adds -ten_J^T t to
// d->qfrc_passive. It has no state: the tension is a function of MuJoCo's state and ctrl.
// No heap allocation, no exception, in Compute.
#pragma once

#include <mujoco/mujoco.h>

#include <memory>

#include "plugin/mujoco/contact_model.h"
#include "plugin/mujoco/contact_state.h"
#include "plugin/mujoco/implicit_integration.h"

namespace biomorph {

class TendonPlugin {
 public:
  // Validates the instance (throws ConfigError).
  TendonPlugin(const mjModel* m, int instance);

  const TendonModel& model() const { return model_; }
  const TendonOutputs& outputs() const { return outputs_; }
  TendonOutputs& mutable_outputs() { return outputs_; }

  void Reset() {
    outputs_ = TendonOutputs();
    if (integrator_) integrator_->Reset();
  }
  // Ends with the tendon's linearization and, in the model's last biomorph instance, the implicit
  // system's latch (implicit_integration.h).
  void Compute(const mjModel* m, mjData* d);

  const ImplicitElement& implicit_element() const { return implicit_element_; }
  void set_integrator(std::unique_ptr<ImplicitIntegrator> integrator) { integrator_ = std::move(integrator); }
  ImplicitIntegrator* integrator() const { return integrator_.get(); }
  void Advance(const mjModel* m, mjData* d) {
    if (integrator_) integrator_->Advance(m, d);
  }

 private:
  TendonModel model_;
  TendonOutputs outputs_;
  ImplicitElement implicit_element_;
  std::unique_ptr<ImplicitIntegrator> integrator_;
};

// The motor displacement q (m) the tendon's motor commands in d: its control, clamped to the
// actuator's ctrlrange when it is limited (and clamping is enabled), 0 for a ligament or a
// non-finite control.
double MotorDisplacement(const mjModel* m, const mjData* d, const TendonConfig& config);

// out += scale * ten_J(row tendon): MuJoCo's sparse tendon Jacobian row, scattered into nv entries.
void AddTendonRow(const mjModel* m, const mjData* d, int tendon, double scale, mjtNum* out);
// The same written over the row's pattern (a model constant) instead of added: what AddTendonRow
// gives onto zeros there, bit for bit; out's other entries are left as they are.
void SetTendonRow(const mjModel* m, const mjData* d, int tendon, double scale, mjtNum* out);

}  // namespace biomorph
