#include "plugin/mujoco/plugin.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <vector>

#include "plugin/mujoco/contact_filter.h"
#include "plugin/mujoco/initial_contact.h"
#include "plugin/mujoco/passive.h"
#include "plugin/mujoco/state_layout.h"

namespace biomorph {
namespace {

struct Entry {
  const mjModel* model;
  const void* buffer;  // fingerprint: a new model at a reused address has another buffer
  std::unique_ptr<PluginInstance> instance;
};

struct Registry {
  std::mutex mutex;
  std::vector<Entry> entries;
  std::atomic<std::uint64_t> generation{1};
  bool installed = false;
  // Read by the callbacks without the lock (written under it by Attach / Detach).
  std::atomic<mjfGeneric> previous_passive{nullptr};
  std::atomic<mjfConFilt> previous_filter{nullptr};
};

Registry& GetRegistry() {
  static Registry* registry = new Registry;  // never destroyed: callbacks may outlive statics
  return *registry;
}

// Per-thread cache of the last lookup, valid while the registry's generation is unchanged.
struct LookupCache {
  const mjModel* model = nullptr;
  std::uint64_t generation = 0;
  const PluginInstance* instance = nullptr;
};
thread_local LookupCache t_cache;
thread_local int t_passive_depth = 0;

const PluginInstance* Lookup(const mjModel* m) {
  Registry& registry = GetRegistry();
  const std::uint64_t generation = registry.generation.load(std::memory_order_acquire);
  if (t_cache.model == m && t_cache.generation == generation) return t_cache.instance;
  const PluginInstance* found = nullptr;
  {
    std::lock_guard<std::mutex> lock(registry.mutex);
    for (const Entry& e : registry.entries) {
      if (e.model == m && e.buffer == m->buffer) {
        found = e.instance.get();
        break;
      }
    }
  }
  t_cache = {m, generation, found};
  return found;
}

}  // namespace

void PassiveCallback(const mjModel* m, mjData* d) {
  Registry& registry = GetRegistry();
  if (t_passive_depth > 0) return;  // a chained callback called back into the plugin
  ++t_passive_depth;
  if (const mjfGeneric previous = registry.previous_passive.load(std::memory_order_acquire)) {
    previous(m, d);
  }
  if (const PluginInstance* instance = Lookup(m)) {
    try {
      ComputePassive(*instance, m, d);
    } catch (...) {
      // ComputePassive does not throw by design; never let an exception cross MuJoCo's C frames.
    }
  }
  --t_passive_depth;
}

int ContactFilterCallback(const mjModel* m, mjData* d, int geom1, int geom2) {
  const PluginInstance* instance = Lookup(m);
  if (instance && instance->OwnsPair(geom1, geom2)) return 1;
  Registry& registry = GetRegistry();
  if (const mjfConFilt previous = registry.previous_filter.load(std::memory_order_acquire)) {
    return previous(m, d, geom1, geom2);
  }
  return DefaultContactFilter(m, geom1, geom2);
}

const PluginInstance& Attach(const mjModel* m, const std::string& model_path) {
  std::unique_ptr<PluginInstance> instance = BuildInstance(m, model_path);  // may throw
  const PluginInstance& result = *instance;
  Registry& registry = GetRegistry();
  std::lock_guard<std::mutex> lock(registry.mutex);
  registry.entries.erase(std::remove_if(registry.entries.begin(), registry.entries.end(),
                                        [m](const Entry& e) { return e.model == m; }),
                         registry.entries.end());
  registry.entries.push_back(Entry{m, m->buffer, std::move(instance)});
  if (!registry.installed) {
    registry.previous_passive = mjcb_passive == &PassiveCallback ? nullptr : mjcb_passive;
    registry.previous_filter =
        mjcb_contactfilter == &ContactFilterCallback ? nullptr : mjcb_contactfilter;
    mjcb_passive = &PassiveCallback;
    mjcb_contactfilter = &ContactFilterCallback;
    registry.installed = true;
  }
  registry.generation.fetch_add(1, std::memory_order_release);
  return result;
}

void Detach(const mjModel* m) {
  Registry& registry = GetRegistry();
  std::lock_guard<std::mutex> lock(registry.mutex);
  registry.entries.erase(std::remove_if(registry.entries.begin(), registry.entries.end(),
                                        [m](const Entry& e) { return e.model == m; }),
                         registry.entries.end());
  if (registry.entries.empty() && registry.installed) {
    if (mjcb_passive == &PassiveCallback) mjcb_passive = registry.previous_passive.load();
    if (mjcb_contactfilter == &ContactFilterCallback) {
      mjcb_contactfilter = registry.previous_filter.load();
    }
    registry.previous_passive = nullptr;
    registry.previous_filter = nullptr;
    registry.installed = false;
  }
  registry.generation.fetch_add(1, std::memory_order_release);
}

const PluginInstance* FindInstance(const mjModel* m) { return Lookup(m); }

void ModelDeleter::operator()(mjModel* m) const {
  if (!m) return;
  Detach(m);
  mj_deleteModel(m);
}

ModelPtr LoadModel(const std::string& path) {
  char error[2048] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (!m) {
    throw ConfigError(path + ": MuJoCo could not load the model: " + error);
  }
  ModelPtr model(m);
  Attach(m, path);  // on error, model's deleter detaches (no-op) and frees m
  return model;
}

void InitializeContacts(const mjModel* m, mjData* d) {
  const PluginInstance* instance = FindInstance(m);
  if (!instance) throw ConfigError("InitializeContacts: the model is not attached");
  mj_kinematics(m, d);
  std::vector<ContactCoordinates> etas(instance->contacts.size());
  for (size_t k = 0; k < instance->contacts.size(); ++k) {
    const ContactInstance& ci = instance->contacts[k];
    ContactSearchResult found;
    try {
      found = FindContactCoordinates(*ci.surface[0], SurfacePose(d, ci.config.side[0]),
                                     *ci.surface[1], SurfacePose(d, ci.config.side[1]),
                                     ContactSearchInput());
    } catch (const SurfaceError& error) {
      throw ConfigError(instance->model_path + ": " + ci.config.element +
                        ": no regular contact point at the current pose: " + error.what());
    }
    if (!(found.gap <= ci.config.tolerance) || !(found.normal_dot <= -std::cos(1e-2))) {
      throw ConfigError(ConfigMessage(instance->model_path, ci.config.element, "tolerance",
                                      std::to_string(ci.config.tolerance),
                                      "is exceeded at the current pose: the contact points are " +
                                          std::to_string(found.gap) + " m apart (n1 . n2 = " +
                                          std::to_string(found.normal_dot) + ")"));
    }
    etas[k] = found.eta;
  }
  WriteInitialState(*instance, d, etas.data());
}

}  // namespace biomorph
