// What both commands start from: the model loaded and attached, a data, and the controller when
// the model configures one. Every failure becomes a one-line CliError (exit code 2).
#pragma once

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/plugin.h"

namespace biomorph {

struct ModelSession {
  ModelPtr model;
  mjData* data = nullptr;
  const PluginInstance* plugin = nullptr;
  std::unique_ptr<HandController> controller;  // null: no biomorph:controller, or disabled

  ModelSession(const std::string& path, bool with_controller);
  ~ModelSession();
  ModelSession(const ModelSession&) = delete;
  ModelSession& operator=(const ModelSession&) = delete;
};

}  // namespace biomorph
