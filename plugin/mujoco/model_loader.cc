#include "plugin/mujoco/model_loader.h"

#include <stdexcept>

namespace biomorph {

namespace {

// MuJoCo's error text on one line: its lines joined by "; ", a line repeating the one before
// dropped (the compiler appends a plugin's warning twice), surrounding blanks trimmed.
std::string OneLine(const std::string& text) {
  std::string out, previous, line;
  for (size_t start = 0; start <= text.size();) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    line = text.substr(start, end - start);
    const size_t first = line.find_first_not_of(" \t\r"), last = line.find_last_not_of(" \t\r");
    line = first == std::string::npos ? "" : line.substr(first, last - first + 1);
    if (!line.empty() && line != previous) {
      if (!out.empty()) out += "; ";
      out += line;
      previous = line;
    }
    start = end + 1;
  }
  return out;
}

}  // namespace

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
