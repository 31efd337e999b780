#include "controller/mujoco/control_callback.h"

#include <algorithm>
#include <mutex>
#include <vector>

#include "controller/mujoco/hand_controller.h"

namespace biomorph {
namespace {

struct Registration {
  const mjModel* m;
  const mjData* d;
  HandController* controller;
};

std::mutex registry_mutex;
std::vector<Registration> registry;
mjfGeneric previous_control = nullptr;
bool installed = false;

void ControlCallback(const mjModel* m, mjData* d) {
  if (previous_control) previous_control(m, d);
  HandController* controller = nullptr;
  {
    std::lock_guard<std::mutex> lock(registry_mutex);
    for (const Registration& r : registry) {
      if (r.d == d && r.m == m) controller = r.controller;
    }
  }
  if (controller) controller->Update(m, d);
}

}  // namespace

void AttachController(const mjModel* m, mjData* d, HandController* controller) {
  std::lock_guard<std::mutex> lock(registry_mutex);
  if (!installed) {
    previous_control = mjcb_control;
    mjcb_control = ControlCallback;
    installed = true;
  }
  registry.erase(std::remove_if(registry.begin(), registry.end(),
                                [d](const Registration& r) { return r.d == d; }),
                 registry.end());
  registry.push_back({m, d, controller});
}

void DetachController(const mjData* d) {
  std::lock_guard<std::mutex> lock(registry_mutex);
  registry.erase(std::remove_if(registry.begin(), registry.end(),
                                [d](const Registration& r) { return r.d == d; }),
                 registry.end());
}

}  // namespace biomorph
