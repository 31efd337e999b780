// What both commands start from: the model loaded (biomorph's plugins are registered by linking
// them) with the command line's --set overrides, a data at the initial state, its plant, and the
// controller when the model configures one. Every failure becomes a one-line CliError (exit code 2).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {

// The command line's --set texts as overrides; ELEMENT `controller` is short for biomorph:controller.
std::vector<ConfigOverride> ParseOverrides(const std::vector<std::string>& texts);

struct ModelSession {
  ModelPtr model;
  DataPtr data_owner;
  mjData* data = nullptr;
  std::unique_ptr<Plant> plant;
  std::unique_ptr<HandController> controller;  // null: no biomorph:controller, or disabled

  ModelSession(const std::string& path, bool with_controller, const std::vector<std::string>& overrides = {});
  // One physics step: the controller's (mj_step1, update, mj_step2), or mj_step without one.
  // Returns false when the state diverged (MuJoCo found it non-finite and reset it).
  bool Step();
  // The stored preload (the plugin instances' `preload` keys) against the controller's first
  // request at the initial state: a one-line warning naming the element that differs most, or ""
  // when every component agrees within 1% + 0.01 N. Leaves the controller and the data as they were.
  std::string PreloadMismatch();

  ModelSession(const ModelSession&) = delete;
  ModelSession& operator=(const ModelSession&) = delete;
};

}  // namespace biomorph
