// Read access to the plugin's state in an mjData, without copying: the views hold Eigen::Maps
// and pointers into d->userdata (state_layout.h) and a pointer to the instance's constants.
// Look a name up once (PluginInstance::ContactIndex / TendonIndex), then view by index:
//
//   const biomorph::PluginInstance& p = *biomorph::FindInstance(m);
//   const int tip = p.ContactIndex("tip1");              // once
//   biomorph::ContactView c = biomorph::GetContact(p, d, tip);
//   double p_n = c.force()(2);                            // normal force, compression positive
//
// The values are those of the last mjcb_passive call on d: after mj_forward, of d's present state;
// after mj_step, of the state at the START of that step (MuJoCo integrates after the callback),
// so call mj_forward (or mj_step1) to read them at the new state. A view stays valid as long as
// d and the instance do.
#pragma once

#include <string>

#include <mujoco/mujoco.h>

#include "plugin/geometry/types.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/mujoco/instance.h"
#include "plugin/mujoco/state_layout.h"

namespace biomorph {

using RowMajorMatrix3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

struct ContactView {
  const ContactInstance* constants;  // config: name, geoms, bounds (fmin, fmax), friction, K...
  const mjtNum* fields;              // the contact's block of d->userdata

  Eigen::Map<const Vec5> eta() const;      // (alpha_f u, v, alpha_o u, v, psi)
  Eigen::Map<const Vec5> eta_dot() const;  // Montana's rates at the current state
  Eigen::Map<const Vec3> origin() const;   // world contact frame origin (application point)
  Eigen::Map<const RowMajorMatrix3> rotation() const;  // world contact frame axes (columns)
  // Wrench on O (geom2's body) in the contact frame: f_tx, f_ty, p_n (compression +), m_x, m_y,
  // m_spin; F (geom1's body) receives the opposite.
  Eigen::Map<const Vec6> force() const;
  Eigen::Map<const Vec6> deflection() const;  // delta x in the contact frame
  double normal_force() const { return fields[layout::kForce + 2]; }

  const std::string& name() const { return constants->config.name; }
  bool separated() const;
  bool slipping() const;
  int status() const;  // layout::kStatus* values
  double energy() const;
  ContactCoordinates coordinates() const;
  RigidTransform X_W_C() const;  // the world contact frame as a rigid transform
};

struct TendonView {
  const TendonInstance* constants;  // config: name, tendon id, motor, tmin, tmax; law: k, L0, t^
  const mjtNum* fields;
  const std::string& name() const { return constants->config.name; }
  double length() const;
  double stretch() const;
  double tension() const;
  double energy() const;
};

// index in [0, instance.contacts.size()) / [0, instance.tendons.size()); d of the same model.
ContactView GetContact(const PluginInstance& instance, const mjData* d, int index);
TendonView GetTendon(const PluginInstance& instance, const mjData* d, int index);

// Total plugin potential energy: the springs' and the tendons' (J).
double PotentialEnergy(const PluginInstance& instance, const mjData* d);

// True once the plugin has initialised d's state (false for a fresh or reset mjData).
bool StateInitialized(const mjData* d);

}  // namespace biomorph
