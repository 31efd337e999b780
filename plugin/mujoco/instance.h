// The constants of one attached model: the validated configuration, the surfaces, the initial
// contact coordinates and what the per-step computation needs to know about the bodies.
// Built once by Attach (plugin.h); read-only afterwards (the callbacks never modify it).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/mujoco/config.h"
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

struct ContactInstance {
  ContactConfig config;
  std::unique_ptr<Surface> surface[2];  // [0] f on geom1's body F, [1] o on geom2's body O
  ChartDomain domain[2];
  BodyAccess access[2];
  ContactCoordinates eta0;  // initial contact coordinates (from the config or qpos0)
  MontanaOptions montana;   // kRolling, or kRolling1Dof for a hinge
  double initial_gap = 0.0;
};

struct TendonInstance {
  TendonConfig config;
  ElasticTendonParameters law;  // rest_length resolved (auto: the length at qpos0)
};

class PluginInstance {
 public:
  const mjModel* model = nullptr;
  std::string model_path;
  std::vector<ContactInstance> contacts;
  std::vector<TendonInstance> tendons;
  int userdata_size = 0;  // entries of d->userdata the plugin uses

  // Index of the contact / tendon named NAME (of biomorph:contact:NAME), or -1.
  int ContactIndex(const std::string& name) const;
  int TendonIndex(const std::string& name) const;

  // True when (g1, g2), in either order, is the geom pair of a contact of this model.
  bool OwnsPair(int g1, int g2) const;

  std::vector<std::pair<int, int>> owned_pairs;  // (min, max) geom ids, sorted
};

// Entries of d->userdata the plugin needs for m (counts the biomorph: elements).
int RequiredUserdata(const mjModel* m);

// Validates m's configuration and computes the constants. Throws ConfigError.
std::unique_ptr<PluginInstance> BuildInstance(const mjModel* m, const std::string& model_path);

// The world pose of a geom's surface frame in d.
RigidTransform SurfacePose(const mjData* d, const SurfaceConfig& side);

}  // namespace biomorph
