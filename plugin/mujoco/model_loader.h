// Loading an MJCF model that uses biomorph's plugins, with errors as exceptions: a convenience for
// C++ callers (the CLI, the tests). The plugins register when this library loads, so plain
// mj_loadXML works as well.
#pragma once

#include <memory>
#include <string>

#include <mujoco/mujoco.h>

#include "plugin/mujoco/config.h"

namespace biomorph {

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using ModelPtr = std::unique_ptr<mjModel, ModelDeleter>;

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

// mj_loadXML; on failure throws ConfigError "<path>: MuJoCo could not load the model: <MuJoCo's
// error on one line>" (which names the plugin instance, key and value for a bad biomorph
// configuration).
ModelPtr LoadModel(const std::string& path);

// mj_makeData; throws std::runtime_error when MuJoCo cannot make it.
DataPtr MakeData(const mjModel* m);

}  // namespace biomorph
