#include "plugin/mujoco/model_loader.h"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "plugin/mujoco/mjcf_override.h"

namespace biomorph {

ModelPtr LoadModel(const std::string& path) {
  char error[4096] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (!m) throw ConfigError(path + ": MuJoCo could not load the model: " + OneLine(error));
  return ModelPtr(m);
}

ConfigOverride ParseConfigOverride(const std::string& text) {
  const auto fail = [&](const std::string& problem) -> ConfigOverride {
    throw ConfigError("--set " + Shortened(text) + ": " + problem + " (expected ELEMENT.KEY=VALUE, e.g. f1_tip.friction=0.8 or controller.kp=400)");
  };
  const size_t eq = text.find('=');
  if (eq == std::string::npos) return fail("has no '='");
  const size_t dot = text.rfind('.', eq);
  if (dot == std::string::npos) return fail("has no '.' between the element and the key");
  ConfigOverride o{text.substr(0, dot), text.substr(dot + 1, eq - dot - 1), text.substr(eq + 1)};
  if (o.element.empty() || o.key.empty() || o.value.empty()) return fail("has an empty element, key or value");
  // A custom text element's tokens are split at white space: neither a key nor a value may hold any.
  if ((o.key + o.value).find_first_of(" \t\n\r\v\f") != std::string::npos) return fail("has white space in its key or value");
  return o;
}

ModelPtr LoadModel(const std::string& path, const std::vector<ConfigOverride>& overrides) {
  if (overrides.empty()) return LoadModel(path);
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw ConfigError(path + ": cannot read the model file");
  std::string xml = text.str();
  for (const ConfigOverride& o : overrides) {
    if (internal::ApplyOverride(xml, o)) continue;
    std::string known;
    for (const std::string& name : internal::OverridableElements(xml)) known += (known.empty() ? "" : ", ") + name;
    throw ConfigError(path + ": --set " + Shortened(o.element) + "." + Shortened(o.key) + "=" + Shortened(o.value) +
                      ": \"" + Shortened(o.element) + "\" is no biomorph plugin instance and no custom text element "
                      "of the model file (" + Shortened(known, 200) + ")");
  }
  // The edited text stands in for the file under its own name: assets and includes resolve from
  // the file's folder as before.
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  const int added = mj_addBufferVFS(&vfs, path.c_str(), xml.data(), static_cast<int>(xml.size()));
  char error[4096] = "";
  mjModel* m = added == 0 ? mj_loadXML(path.c_str(), &vfs, error, sizeof(error)) : nullptr;
  mj_deleteVFS(&vfs);
  if (added != 0) throw ConfigError(path + " (with --set): MuJoCo could not hold the edited model in memory");
  if (!m) throw ConfigError(path + " (with --set): MuJoCo could not load the model: " + OneLine(error));
  return ModelPtr(m);
}

DataPtr MakeData(const mjModel* m) {
  mjData* d = mj_makeData(m);
  if (!d) throw std::runtime_error("mj_makeData failed");
  return DataPtr(d);
}

}  // namespace biomorph
