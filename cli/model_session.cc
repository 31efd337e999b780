#include "cli/model_session.h"

#include <sys/stat.h>

#include "cli/cli_error.h"
#include "controller/mujoco/controller_settings.h"

namespace biomorph {

ModelSession::ModelSession(const std::string& path, bool with_controller) {
  struct stat info;
  if (stat(path.c_str(), &info) != 0) throw CliError(kExitUsage, "cannot open model " + path + ": no such file");
  if (!S_ISREG(info.st_mode)) {
    throw CliError(kExitUsage, "cannot open model " + path + ": " +
                                   (S_ISDIR(info.st_mode) ? "it is a directory" : "it is not a regular file"));
  }
  try {
    model = LoadModel(path);
    data_owner = MakeData(model.get());
    data = data_owner.get();
    plant = std::make_unique<Plant>(model.get());
    // Checked with or without the controller: a misspelt biomorph element is an error either way.
    const bool configured = HasControllerConfig(model.get(), path);
    if (with_controller && configured) {
      controller = std::make_unique<HandController>(model.get(), ReadControllerSettings(model.get(), path), path);
    }
  } catch (const CliError&) {
    throw;
  } catch (const std::exception& e) {
    throw CliError(kExitUsage, e.what());
  }
  mj_forward(model.get(), data);  // the plugin's evaluation at the initial pose
  if (controller) controller->Reset(data);
}

void ModelSession::Step() {
  if (controller) {
    controller->Step(model.get(), data);
  } else {
    mj_step(model.get(), data);
  }
}

}  // namespace biomorph
