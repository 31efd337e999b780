#include "plugin/mujoco/model_loader.h"

#include <stdexcept>

namespace biomorph {


ModelPtr LoadModel(const std::string& path) {
  char error[4096] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (!m) throw ConfigError(path + ": MuJoCo could not load the model: " + OneLine(error));
  return ModelPtr(m);
}

DataPtr MakeData(const mjModel* m) {
  mjData* d = mj_makeData(m);
  if (!d) throw std::runtime_error("mj_makeData failed");
  return DataPtr(d);
}

}  // namespace biomorph
