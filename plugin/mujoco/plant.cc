#include "plugin/mujoco/plant.h"

#include <algorithm>
#include <stdexcept>

#include "plugin/mujoco/contact_plugin.h"
#include "plugin/mujoco/tendon_plugin.h"

namespace biomorph {

ContactCoordinates ContactView::coordinates() const {
  ContactCoordinates c;
  c.alpha_f = eta().head<2>();
  c.alpha_o = eta().segment<2>(2);
  c.psi = eta()(4);
  return c;
}

RigidTransform ContactView::X_W_C() const {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = rotation();
  X.translation() = origin();
  return X;
}

Plant::Plant(const mjModel* m) : m_(m) {
  int contact_slot = -1, tendon_slot = -1;
  mjp_getPlugin(kContactPluginName, &contact_slot);
  mjp_getPlugin(kTendonPluginName, &tendon_slot);
  for (int i = 0; i < m->nplugin; ++i) {
    if (contact_slot >= 0 && m->plugin[i] == contact_slot) contacts_.push_back(i);
    if (tendon_slot >= 0 && m->plugin[i] == tendon_slot) tendons_.push_back(i);
  }
  if (!contacts_.empty()) runner_instance_ = contacts_.front();
  // The implicit integrator's owner is the model's last biomorph instance (implicit_integration.h).
  const int last_contact = contacts_.empty() ? -1 : contacts_.back();
  const int last_tendon = tendons_.empty() ? -1 : tendons_.back();
  owner_instance_ = std::max(last_contact, last_tendon);
  owner_is_contact_ = owner_instance_ >= 0 && owner_instance_ == last_contact;
}

Plant Plant::Subset(const std::vector<int>& contact_indices, const std::vector<int>& tendon_indices) const {
  Plant out = *this;
  out.contacts_.clear();
  out.tendons_.clear();
  for (const int k : contact_indices) out.contacts_.push_back(contacts_.at(k));
  for (const int j : tendon_indices) out.tendons_.push_back(tendons_.at(j));
  return out;
}

namespace {

int IndexOf(const mjModel* m, const std::vector<int>& instances, const std::string& name) {
  for (size_t k = 0; k < instances.size(); ++k) {
    const char* n = mj_id2name(m, mjOBJ_PLUGIN, instances[k]);
    if (n && name == n) return static_cast<int>(k);
  }
  return -1;
}

}  // namespace

int Plant::ContactIndex(const std::string& name) const { return IndexOf(m_, contacts_, name); }
int Plant::TendonIndex(const std::string& name) const { return IndexOf(m_, tendons_, name); }

ContactView Plant::contact(const mjData* d, int k) const {
  const int instance = contacts_.at(k);
  const auto* plugin = reinterpret_cast<const ContactPlugin*>(d->plugin_data[instance]);
  return ContactView{&plugin->model(), d->plugin_state + m_->plugin_stateadr[instance], &plugin->outputs()};
}

TendonView Plant::tendon(const mjData* d, int j) const {
  const auto* plugin = reinterpret_cast<const TendonPlugin*>(d->plugin_data[tendons_.at(j)]);
  return TendonView{&plugin->model(), &plugin->outputs()};
}

double Plant::PotentialEnergy(const mjData* d) const {
  double energy = 0.0;
  for (int k = 0; k < num_contacts(); ++k) energy += contact(d, k).energy();
  for (int j = 0; j < num_tendons(); ++j) energy += tendon(d, j).energy();
  return energy;
}

void Plant::SetContactEvaluationRunner(mjData* d, EvaluationRunner* runner) const {
  if (runner_instance_ < 0) return;
  reinterpret_cast<ContactPlugin*>(d->plugin_data[runner_instance_])->set_evaluation_runner(runner);
}

ImplicitIntegrator* Plant::implicit_integrator(mjData* d) const {
  if (owner_instance_ < 0) return nullptr;
  if (owner_is_contact_) return reinterpret_cast<ContactPlugin*>(d->plugin_data[owner_instance_])->integrator();
  return reinterpret_cast<TendonPlugin*>(d->plugin_data[owner_instance_])->integrator();
}

void ReseatContacts(const mjModel* m, mjData* d) {
  const Plant plant(m);
  for (int k = 0; k < plant.num_contacts(); ++k) {
    d->plugin_state[m->plugin_stateadr[plant.contact_instance(k)] + contact_state::kSeated] = 0.0;
  }
}

}  // namespace biomorph
