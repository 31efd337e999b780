#include "controller/mujoco/plant_monitor.h"

#include <cmath>


namespace biomorph {

PlantMonitor::PlantMonitor(const mjModel* m, const mjData* d) : plant_(m) {
  for (int k = 0; k < plant_.num_contacts(); ++k) {
    const ContactConfig& c = plant_.contact(d, k).constants->config;
    contact_bounds_.push_back({c.fmin, c.fmax, c.spring.friction});
  }
  for (int h = 0; h < plant_.num_tendons(); ++h) {
    const TendonConfig& t = plant_.tendon(d, h).constants->config;
    tendon_bounds_.push_back({t.tmin, t.tmax});
  }
  contacts_.resize(contact_bounds_.size());
  tendons_.resize(tendon_bounds_.size());
}

void PlantMonitor::Observe(const mjModel* m, const mjData* d) {
  ++observations_;
  // MuJoCo resets the state itself after a non-finite acceleration: count that as divergence too.
  non_finite_ |= d->warning[mjWARN_BADQACC].number > 0;
  for (int i = 0; i < m->nq && !non_finite_; ++i) non_finite_ |= !std::isfinite(d->qpos[i]);
  for (int i = 0; i < m->nv && !non_finite_; ++i) non_finite_ |= !std::isfinite(d->qvel[i]);
  bool separated = false;
  for (size_t j = 0; j < contacts_.size(); ++j) {
    const ContactView c = plant_.contact(d, static_cast<int>(j));
    non_finite_ |= !c.force().allFinite();
    separated |= c.separated();
    contacts_[j] = EvaluateContactMargins(c.force().head<3>(), contact_bounds_[j]);
    worst_contact_.Consider(contacts_[j].normal, "contact", c.name(), "normal (p_n - f_min)", d->time);
    worst_contact_.Consider(contacts_[j].friction, "contact", c.name(), "friction (mu p_n - |p_t|)", d->time);
    worst_contact_.Consider(contacts_[j].module, "contact", c.name(), "module (f_max - |p|)", d->time);
  }
  separations_ += separated;
  for (size_t h = 0; h < tendons_.size(); ++h) {
    const TendonView t = plant_.tendon(d, static_cast<int>(h));
    non_finite_ |= !std::isfinite(t.tension());
    tendons_[h] = EvaluateTendonMargins(t.tension(), tendon_bounds_[h]);
    worst_tendon_.Consider(tendons_[h].lower, "tendon", t.name(), "lower (t - t_min)", d->time);
    worst_tendon_.Consider(tendons_[h].upper, "tendon", t.name(), "upper (t_max - t)", d->time);
  }
}

}  // namespace biomorph
