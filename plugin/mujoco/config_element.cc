// See config_element.h.
#include "plugin/mujoco/config_element.h"

namespace biomorph {

std::vector<std::string> SplitList(const std::string& s, char separator) {
  std::vector<std::string> parts;
  std::string current;
  for (char c : s) {
    if (c == separator) {
      parts.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  parts.push_back(current);
  return parts;
}

}  // namespace biomorph
