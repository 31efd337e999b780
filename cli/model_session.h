// What both commands start from: the model loaded (biomorph's plugins are registered by linking
// them), a data at the initial state, its plant, and the controller when the model configures one.
// Every failure becomes a one-line CliError (exit code 2).
#pragma once

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {

struct ModelSession {
  ModelPtr model;
  DataPtr data_owner;
  mjData* data = nullptr;
  std::unique_ptr<Plant> plant;
  std::unique_ptr<HandController> controller;  // null: no biomorph:controller, or disabled

  ModelSession(const std::string& path, bool with_controller);
  // One physics step: the controller's (mj_step1, update, mj_step2), or mj_step without one.
  void Step();
  ModelSession(const ModelSession&) = delete;
  ModelSession& operator=(const ModelSession&) = delete;
};

}  // namespace biomorph
