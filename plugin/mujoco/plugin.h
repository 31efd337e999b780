// biomorph's MuJoCo 2.2.2 adapter: attach a model's configuration, run it from MuJoCo's global
// callbacks, keep its state in mjData.
//
//   biomorph::ModelPtr model = biomorph::LoadModel("models/sphere_plane.xml");  // load + Attach
//   mjData* d = mj_makeData(model.get());
//   mj_step(model.get(), d);                      // the plugin runs inside mj_step
//   const biomorph::PluginInstance* p = biomorph::FindInstance(model.get());
//   biomorph::ContactView c = biomorph::GetContact(*p, d, 0);   // query.h
//
// Callbacks. The first Attach installs mjcb_passive and mjcb_contactfilter, remembering the
// callbacks installed before (they keep being called: the plugin chains them). A callback
// installed after the plugin must call the one it replaces. When the last model detaches, the
// previous callbacks are restored (if the plugin's are still installed). A callback call for a
// model that is not attached (another model, MuJoCo's compile-time test step) only chains.
//  - mjcb_passive: for an attached model, ComputePassive (passive.h) adds the contact wrenches
//    and tendon forces to qfrc_passive. MuJoCo does not call it when the passive flag is
//    disabled (then the plugin does nothing).
//  - mjcb_contactfilter: rejects MuJoCo's contacts between the two geoms of every configured
//    contact; every other pair gets the previously installed filter's answer, or MuJoCo's own
//    test (contact_filter.h) when there was none. Explicit <pair> elements are not filtered by
//    MuJoCo at all.
// Several models, and several mjData per model, can run at once; each model has its own
// configuration and each mjData its own state. Attach/Detach take a lock; the callbacks read a
// per-thread cache and do not allocate. Do not Detach (or delete) a model while it is stepped.
#pragma once

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/instance.h"

namespace biomorph {

// Validates m's biomorph: configuration (ConfigError on any problem, nothing installed then),
// computes the constants at the model's initial pose qpos0 and registers m. Attaching an attached
// model replaces its configuration. model_path only names the model in messages.
const PluginInstance& Attach(const mjModel* m, const std::string& model_path);

// Unregisters m (no-op if unknown). Call it before mj_deleteModel(m).
void Detach(const mjModel* m);

// The attached instance of m, or nullptr.
const PluginInstance* FindInstance(const mjModel* m);

struct ModelDeleter {
  void operator()(mjModel* m) const;  // Detach, then mj_deleteModel
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

// mj_loadXML (its error text wrapped in a ConfigError naming the file) followed by Attach.
ModelPtr LoadModel(const std::string& path);

// Recomputes the contact coordinates from d's current pose (qpos; runs mj_kinematics) instead of
// the configured / qpos0 ones, e.g. after mj_resetDataKeyframe, and stamps d's state with
// d->time. Throws ConfigError when m is not attached or a contact is not closed (its points
// farther apart than the contact's tolerance, or normals not opposite).
void InitializeContacts(const mjModel* m, mjData* d);

// The installed callbacks (exposed for callers that manage callbacks themselves).
void PassiveCallback(const mjModel* m, mjData* d);
int ContactFilterCallback(const mjModel* m, mjData* d, int geom1, int geom2);

}  // namespace biomorph
