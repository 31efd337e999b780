#include "cli/model_session.h"

#include <sys/stat.h>

#include "cli/cli_error.h"
#include "controller/mujoco/controller_settings.h"

namespace biomorph {

ModelSession::ModelSession(const std::string& path, bool with_controller) {
  struct stat info;
  if (stat(path.c_str(), &info) != 0 || !S_ISREG(info.st_mode)) {
    throw CliError(kExitUsage, "cannot open model " + path + ": no such file");
  }
  try {
    model = LoadModel(path);
    data_owner = MakeData(model.get());
    data = data_owner.get();
    plant = std::make_unique<Plant>(model.get());
    if (with_controller && HasControllerConfig(model.get())) {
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
