// The constants of one biomorph.contact or biomorph.tendon plugin instance: the validated
// configuration, the surfaces, the initial contact coordinates and what the per-step computation
// needs to know about the bodies. Built by the instance's init (register.cc) from the model and its
// initial pose qpos0; read-only afterwards.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/mujoco/config.h"
#include "plugin/mujoco/initial_contact.h"
#include "plugin/physics/elastic_tendon.h"
#include "plugin/surfaces/surface.h"

namespace biomorph {

// How the plugin applies a wrench to a body.
struct BodyAccess {
  int body = -1;
  bool has_dofs = false;  // false: welded to the world, nothing to apply
  // A top-level body whose only joint is free: the wrench maps onto its 6 dofs directly
  // (checked against mj_applyFT in tests/plugin); otherwise mj_applyFT.
  bool free_root = false;
  int free_dof = -1;
  int free_joint = -1;
};

struct ContactModel {
  ContactConfig config;
  std::shared_ptr<const Surface> surface[2];  // [0] f on geom1's body F, [1] o on geom2's body O
  ChartDomain domain[2];
  // Each surface's atlas (surfaces/surface.h): chart 0 is surface[s] itself (eta0's chart), then
  // its AlternativeCharts(), all in the same surface frame S. The state says which chart each
  // side's coordinates are in (contact_state::kChart).
  std::vector<std::shared_ptr<const Surface>> charts[2];
  std::vector<ChartDomain> chart_domains[2];
  BodyAccess access[2];
  ContactCoordinates eta0;  // initial contact coordinates (from the config or qpos0)
  MontanaOptions montana;   // kRolling; kRolling1Dof for a hinge, kRollingSpin for a point contact
  double initial_gap = 0.0;
};

struct TendonModel {
  TendonConfig config;
  ElasticTendonParameters law;  // rest_length resolved (auto: the length at qpos0)
};

// Validates instance `instance` of m and computes its constants. d is an mjData of m whose
// kinematics (mj_kinematics) are those of the initial pose qpos0. Throws ConfigError.
ContactModel BuildContactModel(const mjModel* m, const mjData* d, int instance);
// The tendon's rest length `auto` is MuJoCo's tendon_length0 (its length at qpos0). Throws ConfigError.
TendonModel BuildTendonModel(const mjModel* m, int instance);

// The world pose of a geom's surface frame in d.
RigidTransform SurfacePose(const mjData* d, const SurfaceConfig& side);

// The contact search at d's pose for `model`'s surfaces: the given coordinates kept, the others
// searched (from guess when given, else from a coarse grid). Throws SurfaceError at a chart
// singularity. Used at the initial pose and whenever anchors are (re)seated (contact_plugin.h).
ContactSearchResult SearchContact(const ContactModel& model, const mjData* d, const ContactCoordinates* guess = nullptr);

}  // namespace biomorph
