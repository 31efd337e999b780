// The biomorph plant of a model, read without copying: which of its plugin instances are biomorph
// contacts and tendons (Plant, model-level), and views of one contact or tendon of an mjData
// (its constants, its state in d->plugin_state and its outputs in the instance's plugin data).
// Nothing here is global: any number of models, and of mjData per model, at once.
//
//   const biomorph::Plant plant(m);
//   const int tip = plant.ContactIndex("tip1");            // look a name up once
//   mj_forward(m, d);
//   biomorph::ContactView c = plant.contact(d, tip);
//   double p_n = c.force()(2);                              // normal force, compression positive
//
// The values are those of the last evaluation on d: after mj_forward, of d's present state; after
// mj_step, of the state at the START of that step (MuJoCo integrates after computing), so call
// mj_forward (or mj_step1) to read them at the new state. A view stays valid as long as d does.
#pragma once

#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "plugin/geometry/types.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/mujoco/contact_model.h"
#include "plugin/mujoco/contact_state.h"

namespace biomorph {

class EvaluationRunner;
class ImplicitIntegrator;

struct ContactView {
  const ContactModel* constants;   // config: name, geoms, bounds (fmin, fmax), friction, K...
  const mjtNum* state;             // contact_state layout (contact_state.h)
  const ContactOutputs* outputs;

  // The anchors' coordinates, alpha_f in chart(0) and alpha_o in chart(1) of their surfaces'
  // atlases (ContactModel::charts; 0 is the surface's own chart).
  Eigen::Map<const Vec5> eta() const { return Eigen::Map<const Vec5>(state + contact_state::kEta); }
  int chart(int side) const { return static_cast<int>(state[contact_state::kChart + side]); }
  const Vec5& eta_dot() const { return outputs->eta_dot; }  // Montana's rates at the current state
  const Vec3& origin() const { return outputs->p_WC; }      // world contact frame origin (m)
  const Mat3& rotation() const { return outputs->R_WC; }    // world contact frame axes (columns)
  // The contact frame's motion at the state (the bodies' and the anchors' at eta'): its origin's
  // velocity (m/s) and its axes' angular velocity (rad/s), world.
  const Vec3& origin_velocity() const { return outputs->v_WC; }
  const Vec3& angular_velocity() const { return outputs->w_WC; }
  // Wrench on O (geom2's body) in the contact frame: f_tx, f_ty, p_n (compression +), m_x, m_y,
  // m_spin; F (geom1's body) receives the opposite.
  const Vec6& force() const { return outputs->force; }
  const Vec6& deflection() const { return outputs->deflection; }  // delta x in the contact frame
  // Under backward_euler (else zeros, deflection_rate_set() false): the deflection's own rate at the
  // state, which the implicit step's constant takes (plugin/README.md "Integration").
  const Vec6& deflection_rate() const { return outputs->deflection_rate; }
  bool deflection_rate_set() const { return outputs->deflection_rate_set; }
  double normal_force() const { return outputs->force(2); }

  const std::string& name() const { return constants->config.name; }
  bool separated() const { return state[contact_state::kSeparated] != 0.0; }
  bool slipping() const { return outputs->slipping; }
  ContactStatus status() const { return outputs->status; }
  double energy() const { return outputs->energy; }
  ContactCoordinates coordinates() const;
  RigidTransform X_W_C() const;  // the world contact frame as a rigid transform
};

struct TendonView {
  const TendonModel* constants;  // config: name, tendon id, motor, tmin, tmax; law: k, L0, t^
  const TendonOutputs* outputs;
  const std::string& name() const { return constants->config.name; }
  double length() const { return outputs->length; }
  double stretch() const { return outputs->stretch; }
  double tension() const { return outputs->tension; }
  double energy() const { return outputs->energy; }
};

class Plant {
 public:
  // The biomorph.contact and biomorph.tendon instances of m, each in model order. An m without
  // any is an empty plant.
  explicit Plant(const mjModel* m);
  // The plant of this one's contacts and tendons at the given indices, in the order given (a hand's
  // out of a model of several). SetContactEvaluationRunner and implicit_integrator still serve the
  // whole model: the evaluation runner and the implicit step are the model's, not a hand's.
  Plant Subset(const std::vector<int>& contact_indices, const std::vector<int>& tendon_indices) const;

  int num_contacts() const { return static_cast<int>(contacts_.size()); }
  int num_tendons() const { return static_cast<int>(tendons_.size()); }
  int contact_instance(int k) const { return contacts_.at(k); }  // plugin instance id
  int tendon_instance(int j) const { return tendons_.at(j); }
  // Index (not instance id) of the contact / tendon whose instance is named `name`, or -1.
  int ContactIndex(const std::string& name) const;
  int TendonIndex(const std::string& name) const;

  // k in [0, num_contacts()), j in [0, num_tendons()); d an mjData of the plant's model.
  ContactView contact(const mjData* d, int k) const;
  TendonView tendon(const mjData* d, int j) const;

  // Total plugin potential energy in d: the springs' and the tendons' (J).
  double PotentialEnergy(const mjData* d) const;

  // SetContactEvaluationRunner (evaluation_runner.h) and FindImplicitIntegrator
  // (implicit_integration.h) for d, from the instances found at construction: no lookup by name,
  // for the per-step path.
  void SetContactEvaluationRunner(mjData* d, EvaluationRunner* runner) const;
  ImplicitIntegrator* implicit_integrator(mjData* d) const;  // null: explicit, or no instance

 private:
  const mjModel* m_;
  std::vector<int> contacts_, tendons_;
  // The model-wide services' instances: the first contact (the evaluation runner's) and the last
  // biomorph instance (the implicit integrator's owner), -1 where there is none.
  int runner_instance_ = -1, owner_instance_ = -1;
  bool owner_is_contact_ = false;
};

// Unseats every biomorph contact of d: the next evaluation (mj_forward, mj_step) seats the anchors
// at the contact points of d's pose then (contact_plugin.h). For a pose set by hand mid-run.
void ReseatContacts(const mjModel* m, mjData* d);

}  // namespace biomorph
