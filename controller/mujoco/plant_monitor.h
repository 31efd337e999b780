// Watches the plant's own forces — the plugin's spring forces and tendon tensions, not the
// commanded ones — against the bounds of chapter 3 over a whole simulation: per contact the
// minimum normal force, the friction cone and the force module; per tendon the tension bounds;
// separations (unilateral contacts that opened) and non-finite state.
#pragma once

#include <vector>

#include <mujoco/mujoco.h>

#include "controller/checks/force_margins.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {

class PlantMonitor {
 public:
  // The bounds of m's biomorph contacts and tendons (read from d's plugin instances).
  PlantMonitor(const mjModel* m, const mjData* d);

  // Reads d's plugin state (the values of the last mj_forward / mj_step) and updates the worst
  // margins seen so far. Does not allocate unless a new worst margin is found.
  void Observe(const mjModel* m, const mjData* d);

  // Margins at the last observation.
  const std::vector<ContactMargins>& contacts() const { return contacts_; }
  const std::vector<TendonMargins>& tendons() const { return tendons_; }

  // Over every observation.
  const WorstMargin& worst_contact() const { return worst_contact_; }
  const WorstMargin& worst_tendon() const { return worst_tendon_; }
  int separations() const { return separations_; }  // observations with a separated contact
  bool non_finite() const { return non_finite_; }   // a NaN/inf in qpos, qvel or a force
  int observations() const { return observations_; }

  const ContactBounds& contact_bounds(int j) const { return contact_bounds_[j]; }
  const TendonBounds& tendon_bounds(int h) const { return tendon_bounds_[h]; }

 private:
  Plant plant_;
  std::vector<ContactBounds> contact_bounds_;
  std::vector<TendonBounds> tendon_bounds_;
  std::vector<ContactMargins> contacts_;
  std::vector<TendonMargins> tendons_;
  WorstMargin worst_contact_, worst_tendon_;
  int separations_ = 0;
  bool non_finite_ = false;
  int observations_ = 0;
};

}  // namespace biomorph
