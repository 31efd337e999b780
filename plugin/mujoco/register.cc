// The registration layer: the two mjpPlugin structs and their callbacks, forwarding to
// ContactPlugin and TendonPlugin (contact_plugin.h, tendon_plugin.h).
#include "plugin/mujoco/register.h"

#include <atomic>
#include <exception>
#include <iterator>
#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/contact_plugin.h"
#include "plugin/mujoco/tendon_plugin.h"
#include "plugin/mujoco/visualize.h"

// The MuJoCo version the registration accepts; the tests build a variant of the library that
// expects another one, to check the refusal (tests/plugin/CMakeLists.txt).
#ifndef BIOMORPH_EXPECTED_MUJOCO_VERSION
#define BIOMORPH_EXPECTED_MUJOCO_VERSION mjVERSION_HEADER
#endif

namespace biomorph {
namespace {

std::atomic<int> g_live_instances{0};

// Reports a failed init: the message goes to mju_warning (which MuJoCo's compiler appends to its
// error, and the Python bindings raise), then MuJoCo is told with -1.
int InitFailed(const char* message) {
  mju_warning("%s", message);
  return -1;
}

// Puts d's kinematics at the initial pose qpos0: init runs on a raw mjData, before mj_resetData.
void InitialPose(const mjModel* m, mjData* d) {
  mju_copy(d->qpos, m->qpos0, m->nq);
  for (int b = 0; b < m->nbody; ++b) {
    const int id = m->body_mocapid[b];
    if (id < 0) continue;
    mju_copy3(d->mocap_pos + 3 * id, m->body_pos + 3 * b);
    mju_copy4(d->mocap_quat + 4 * id, m->body_quat + 4 * b);
  }
  mj_kinematics(m, d);
}

template <typename T>
T* Instance(const mjData* d, int instance) {
  return reinterpret_cast<T*>(d->plugin_data[instance]);
}

// init: builds the instance's object (make() returns it) into d's plugin data. A bad configuration
// (any exception) is reported the way MuJoCo asks for: nothing thrown into its C frames.
template <typename Make>
int Init(mjData* d, int instance, const char* plugin, Make make) {
  try {
    d->plugin_data[instance] = reinterpret_cast<uintptr_t>(make());
    ++g_live_instances;
    return 0;
  } catch (const std::exception& e) {
    return InitFailed(e.what());
  } catch (...) {
    return InitFailed((std::string(plugin) + ": unknown error while building the instance").c_str());
  }
}

template <typename T>
void Destroy(mjData* d, int instance) {
  if (!d->plugin_data[instance]) return;
  delete Instance<T>(d, instance);
  d->plugin_data[instance] = 0;
  --g_live_instances;
}

// copy: mj_copyData has copied the state and kept dest's own plugin data; the outputs follow, and
// the owner's implicit system (implicit_integration.h).
template <typename T>
void CopyOutputs(mjData* dest, const mjModel*, const mjData* src, int instance) {
  Instance<T>(dest, instance)->mutable_outputs() = Instance<T>(src, instance)->outputs();
  ImplicitIntegrator* to = Instance<T>(dest, instance)->integrator();
  const ImplicitIntegrator* from = Instance<T>(src, instance)->integrator();
  if (to && from) to->CopyStateFrom(*from);
}

// The owner of the model's implicit system gets it (implicit_integration.h).
template <typename T>
T* WithIntegrator(const mjModel* m, const mjData* d, int instance, T* made) {
  std::unique_ptr<T> plugin(made);
  plugin->set_integrator(MakeImplicitIntegrator(m, d, instance, &plugin->implicit_element()));
  return plugin.release();
}

// advance: the springs' implicit step, in mj_advance.
template <typename T>
void Advance(const mjModel* m, mjData* d, int instance) {
  Instance<T>(d, instance)->Advance(m, d);
}

mjpPlugin ContactPluginStruct() {
  mjpPlugin p;
  mjp_defaultPlugin(&p);
  p.name = kContactPluginName;
  p.nattribute = static_cast<int>(std::size(kContactKeys));
  p.attributes = kContactKeys;
  p.capabilityflags = mjPLUGIN_PASSIVE;
  p.nstate = +[](const mjModel*, int) { return contact_state::kSize; };
  p.init = +[](const mjModel* m, mjData* d, int instance) {
    return Init(d, instance, kContactPluginName, [&] {
      InitialPose(m, d);
      return WithIntegrator(m, d, instance, new ContactPlugin(m, d, instance));
    });
  };
  p.destroy = &Destroy<ContactPlugin>;
  p.reset = +[](const mjModel*, mjtNum* state, void* data, int) {
    if (data) static_cast<ContactPlugin*>(data)->Reset(state);
  };
  p.copy = &CopyOutputs<ContactPlugin>;
  p.compute = +[](const mjModel* m, mjData* d, int instance, int) {
    Instance<ContactPlugin>(d, instance)->Compute(m, d, d->plugin_state + m->plugin_stateadr[instance]);
  };
  // advance: marks the step completed (the next evaluation commits the coordinates) and, on the
  // instance that owns it, the springs' implicit step.
  p.advance = +[](const mjModel* m, mjData* d, int instance) {
    ContactPlugin::StepCompleted(d->plugin_state + m->plugin_stateadr[instance]);
    Advance<ContactPlugin>(m, d, instance);
  };
  p.visualize = +[](const mjModel* m, mjData* d, const mjvOption* opt, mjvScene* scn, int instance) {
    const ContactPlugin* plugin = Instance<ContactPlugin>(d, instance);
    try {
      DrawContact(m, opt, plugin->model(), plugin->outputs(), scn);
    } catch (...) {
      // Drawing never stops MuJoCo's scene update.
    }
  };
  return p;
}

mjpPlugin TendonPluginStruct() {
  mjpPlugin p;
  mjp_defaultPlugin(&p);
  p.name = kTendonPluginName;
  p.nattribute = static_cast<int>(std::size(kTendonKeys));
  p.attributes = kTendonKeys;
  p.capabilityflags = mjPLUGIN_PASSIVE;
  p.nstate = +[](const mjModel*, int) { return 0; };
  p.init = +[](const mjModel* m, mjData* d, int instance) {
    return Init(d, instance, kTendonPluginName,
                [&] { return WithIntegrator(m, d, instance, new TendonPlugin(m, instance)); });
  };
  p.destroy = &Destroy<TendonPlugin>;
  p.reset = +[](const mjModel*, mjtNum*, void* data, int) {
    if (data) static_cast<TendonPlugin*>(data)->Reset();
  };
  p.copy = &CopyOutputs<TendonPlugin>;
  p.advance = &Advance<TendonPlugin>;
  p.compute = +[](const mjModel* m, mjData* d, int instance, int) {
    Instance<TendonPlugin>(d, instance)->Compute(m, d);
  };
  return p;
}

void Register() {
  const std::string mismatch = internal::VersionMismatch(mj_version(), BIOMORPH_EXPECTED_MUJOCO_VERSION);
  if (!mismatch.empty()) {
    mju_warning("%s", mismatch.c_str());
    return;
  }
  const mjpPlugin contact = ContactPluginStruct();
  const mjpPlugin tendon = TendonPluginStruct();
  mjp_registerPlugin(&contact);
  mjp_registerPlugin(&tendon);
}

}  // namespace

bool PluginsRegistered() {
  int slot = -1;
  return mjp_getPlugin(kContactPluginName, &slot) != nullptr && mjp_getPlugin(kTendonPluginName, &slot) != nullptr;
}

int BuiltMujocoVersion() { return BIOMORPH_EXPECTED_MUJOCO_VERSION; }

std::string BuiltMujocoVersionString() {
  const int v = BuiltMujocoVersion();
  return std::to_string(v / 1000000) + "." + std::to_string(v / 1000 % 1000) + "." + std::to_string(v % 1000);
}

namespace internal {

std::string VersionMismatch(int library, int headers) {
  if (library == headers) return "";
  auto text = [](int v) {
    return std::to_string(v / 1000000) + "." + std::to_string(v / 1000 % 1000) + "." + std::to_string(v % 1000);
  };
  return "biomorph: not registering biomorph.contact and biomorph.tendon: built against MuJoCo " + text(headers) +
         " headers, but the loaded libmujoco is " + text(library) +
         " (mj_version); rebuild biomorph against this MuJoCo (requirements.txt pins the version)";
}

int LiveInstances() { return g_live_instances.load(); }

}  // namespace internal
}  // namespace biomorph

mjPLUGIN_LIB_INIT(biomorph) { biomorph::Register(); }
