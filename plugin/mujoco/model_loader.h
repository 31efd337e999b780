// Loading an MJCF model that uses biomorph's plugins, with errors as exceptions: a convenience for
// C++ callers (the CLI, the tests). The plugins register when this library loads, so plain
// mj_loadXML works as well.
#pragma once

#include <memory>
#include <string>
#include <vector>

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

// One `--set ELEMENT.KEY=VALUE`: a key of a plugin instance (ELEMENT its name: a biomorph.contact or
// biomorph.tendon instance) or of a custom text element of key=value tokens (ELEMENT its name, e.g.
// biomorph:controller), replaced or added before the model compiles.
struct ConfigOverride {
  std::string element, key, value;
};
// "ELEMENT.KEY=VALUE" (ELEMENT is what comes before the last '.' ahead of the '='). Throws
// ConfigError naming the text when it has no '.', no '=', an empty part, or white space in KEY or VALUE.
ConfigOverride ParseConfigOverride(const std::string& text);

// LoadModel with the overrides applied, in order, to the file's text before MuJoCo parses it
// (mjcf_override.h): the compiler validates them as it validates the file (a bad value or an
// unknown key is its error naming the instance, key and value). An ELEMENT that names no biomorph
// plugin instance and no custom text element of the file throws ConfigError naming the override
// and listing what exists.
ModelPtr LoadModel(const std::string& path, const std::vector<ConfigOverride>& overrides);

// mj_makeData; throws std::runtime_error when MuJoCo cannot make it.
DataPtr MakeData(const mjModel* m);

}  // namespace biomorph
