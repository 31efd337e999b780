#include "controller/mujoco/controller_settings.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <vector>

#include "plugin/mujoco/config.h"

namespace biomorph {
namespace {

constexpr const char* kElement = "biomorph:controller";

// The key=value pairs of the element, consumed key by key; leftovers are unknown keys.
class Pairs {
 public:
  Pairs(const std::string& path, const std::string& data) : path_(path) {
    std::istringstream in(data);
    std::string token;
    while (in >> token) {
      const auto eq = token.find('=');
      if (eq == std::string::npos || eq == 0 || eq + 1 == token.size()) {
        Fail("", token, "is not a key=value pair");
      }
      if (!pairs_.emplace(token.substr(0, eq), token.substr(eq + 1)).second) {
        Fail(token.substr(0, eq), token.substr(eq + 1), "is given twice");
      }
    }
  }
  [[noreturn]] void Fail(const std::string& key, const std::string& value, const std::string& why) const {
    throw ConfigError(ConfigMessage(path_, kElement, key, value, why));
  }
  bool Take(const std::string& key, std::string* value) {
    auto it = pairs_.find(key);
    if (it == pairs_.end()) return false;
    *value = it->second;
    pairs_.erase(it);
    return true;
  }
  double Number(const std::string& key, double fallback, double min, bool min_inclusive) {
    std::string text;
    if (!Take(key, &text)) return fallback;
    return Parse(key, text, min, min_inclusive);
  }
  Vec3 Vector(const std::string& key, const Vec3& fallback) {
    std::string text;
    if (!Take(key, &text)) return fallback;
    std::vector<double> values;
    std::stringstream in(text);
    std::string part;
    while (std::getline(in, part, ',')) values.push_back(Parse(key, part, -INFINITY, true));
    if (values.size() != 3) Fail(key, text, "must be three comma-separated numbers");
    return Vec3(values[0], values[1], values[2]);
  }
  void CheckNoneLeft() const {
    if (!pairs_.empty()) Fail(pairs_.begin()->first, pairs_.begin()->second, "is not a controller key");
  }

 private:
  double Parse(const std::string& key, const std::string& text, double min, bool min_inclusive) const {
    errno = 0;
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (end == text.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(x)) {
      Fail(key, text, "is not a finite number");
    }
    if (min_inclusive ? x < min : x <= min) {
      Fail(key, text, std::string("must be ") + (min_inclusive ? ">= " : "> ") + std::to_string(min));
    }
    return x;
  }
  std::string path_;
  std::map<std::string, std::string> pairs_;
};

int FindElement(const mjModel* m) {
  for (int i = 0; i < m->ntext; ++i) {
    if (std::string(m->names + m->name_textadr[i]) == kElement) return i;
  }
  return -1;
}

}  // namespace

bool HasControllerConfig(const mjModel* m) { return FindElement(m) >= 0; }

ControllerSettings ReadControllerSettings(const mjModel* m, const std::string& model_path) {
  const int id = FindElement(m);
  if (id < 0) {
    throw ConfigError(ConfigMessage(model_path, kElement, "", "", "is missing (add <custom><text name=\"biomorph:controller\" data=\"object=...\"/>)"));
  }
  Pairs pairs(model_path, std::string(m->text_data + m->text_adr[id], m->text_size[id] > 0 ? m->text_size[id] - 1 : 0));
  ControllerSettings s;
  if (!pairs.Take("object", &s.object)) pairs.Fail("object", "", "is required: the manipulated body's name");
  s.rate = pairs.Number("rate", s.rate, 0.0, false);
  s.kp = pairs.Number("kp", s.kp, 0.0, true);
  s.kv = pairs.Number("kv", s.kv, 0.0, true);
  s.trajectory.start = pairs.Number("start", s.trajectory.start, 0.0, true);
  s.trajectory.duration = pairs.Number("duration", s.trajectory.duration, 0.0, false);
  s.trajectory.translation_W = pairs.Vector("translation", s.trajectory.translation_W);
  s.trajectory.axis_B = pairs.Vector("axis", s.trajectory.axis_B);
  if (s.trajectory.axis_B.norm() < 1e-12) pairs.Fail("axis", "0,0,0", "must be a non-zero vector");
  s.trajectory.angle = pairs.Number("angle_deg", 0.0, -INFINITY, true) * M_PI / 180.0;
  s.kappa = pairs.Number("kappa", s.kappa, 0.0, false);
  s.beta = pairs.Number("beta", s.beta, 0.0, true);
  s.jdot_step = pairs.Number("jdot_step", s.jdot_step, 0.0, false);
  std::string text;
  if (pairs.Take("internal", &text)) {
    if (text == "optimize") {
      s.internal = InternalForceMode::kOptimize;
    } else if (text == "zero") {
      s.internal = InternalForceMode::kZero;
    } else {
      pairs.Fail("internal", text, "must be optimize or zero");
    }
  }
  if (pairs.Take("warm_start", &text)) {
    if (text != "true" && text != "false") pairs.Fail("warm_start", text, "must be true or false");
    s.warm_start = text == "true";
  }
  pairs.CheckNoneLeft();
  return s;
}

}  // namespace biomorph
