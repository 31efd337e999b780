#include "cli/model_session.h"

#include <sys/stat.h>

#include "cli/cli_error.h"
#include "controller/mujoco/control_callback.h"
#include "controller/mujoco/controller_settings.h"

namespace biomorph {

ModelSession::ModelSession(const std::string& path, bool with_controller) {
  struct stat info;
  if (stat(path.c_str(), &info) != 0 || !S_ISREG(info.st_mode)) {
    throw CliError(kExitUsage, "cannot open model " + path + ": no such file");
  }
  try {
    model = LoadModel(path);
    plugin = FindInstance(model.get());
    data = mj_makeData(model.get());
    if (with_controller && HasControllerConfig(model.get())) {
      controller = std::make_unique<HandController>(model.get(), *plugin,
                                                    ReadControllerSettings(model.get(), path));
    }
  } catch (const CliError&) {
    throw;
  } catch (const std::exception& e) {
    throw CliError(kExitUsage, e.what());
  }
  mj_forward(model.get(), data);  // initialises the plugin's state at the initial pose
  if (controller) {
    controller->Reset(data);
    AttachController(model.get(), data, controller.get());
  }
}

ModelSession::~ModelSession() {
  if (data) {
    DetachController(data);
    mj_deleteData(data);
  }
}

}  // namespace biomorph
