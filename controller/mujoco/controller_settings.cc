#include "controller/mujoco/controller_settings.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "controller/mujoco/waypoint_settings.h"
#include "plugin/mujoco/config.h"
#include "plugin/mujoco/config_element.h"
#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {
namespace {

Vec3 Vector3(const ConfigElement& e, const std::string& key, const Vec3& fallback, double max_norm) {
  if (!e.Has(key)) return fallback;
  const std::vector<double> v = e.Vector(key, 3, "three comma-separated numbers");
  const Vec3 x(v[0], v[1], v[2]);
  if (!(x.norm() <= max_norm)) e.Fail(key, e.Raw(key), "must have a length of at most " + std::to_string(max_norm));
  return x;
}

// A comma-separated list of biomorph.contact instance names of m, or "all".
std::vector<std::string> ContactList(const ConfigElement& e, const std::string& key, const mjModel* m) {
  if (!e.Has(key)) return {};
  const std::vector<std::string> names = SplitList(e.Raw(key), ',');
  if (names.size() == 1 && names[0] == "all") return names;
  const Plant plant(m);
  for (const std::string& name : names) {
    if (plant.ContactIndex(name) < 0) e.Fail(key, e.Raw(key), "names \"" + Shortened(name) + "\", which is not a biomorph.contact instance (give names, comma-separated, or all)");
  }
  return names;
}

std::string Lowercase(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Edit distance of two short names (a misspelling is a distance of one or two).
size_t Distance(const std::string& a, const std::string& b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// The custom element names of m: text, numeric and tuple elements.
std::vector<std::string> CustomNames(const mjModel* m) {
  std::vector<std::string> names;
  for (int i = 0; i < m->ntext; ++i) names.emplace_back(m->names + m->name_textadr[i]);
  for (int i = 0; i < m->nnumeric; ++i) names.emplace_back(m->names + m->name_numericadr[i]);
  for (int i = 0; i < m->ntuple; ++i) names.emplace_back(m->names + m->name_tupleadr[i]);
  return names;
}

int FindElement(const mjModel* m, const std::string& model_path) {
  // Every custom element whose name starts with "biomorph" (in any case) is meant for biomorph: one
  // that is not the controller's own is an error, so a misspelt name does not run without a word.
  for (const std::string& name : CustomNames(m)) {
    if (Lowercase(name.substr(0, 8)) != "biomorph") continue;
    if (name == kControllerElement) continue;
    std::string hint;
    if (Lowercase(name).rfind("biomorph:contact:", 0) == 0 || Lowercase(name).rfind("biomorph:tendon:", 0) == 0) {
      hint = "contacts and tendons are configured as <extension><plugin plugin=\"biomorph.contact\"> (or "
             "biomorph.tendon) instances (plugin/README.md)";
    } else if (Distance(Lowercase(name), kControllerElement) <= 3) {
      hint = std::string("did you mean \"") + kControllerElement + "\"?";
    } else {
      hint = std::string("the only biomorph custom element is \"") + kControllerElement + "\"";
    }
    throw ConfigError(ConfigLocation(model_path, "custom element \"" + Shortened(name) + "\"", "") +
                      " is not a biomorph element: " + hint);
  }
  for (int i = 0; i < m->ntext; ++i) {
    if (std::string(m->names + m->name_textadr[i]) == kControllerElement) return i;
  }
  return -1;
}

}  // namespace

bool HasControllerConfig(const mjModel* m, const std::string& model_path) { return FindElement(m, model_path) >= 0; }

ConfigOverride ParseSettingOverride(const std::string& text) {
  ConfigOverride o = ParseConfigOverride(text);
  if (o.element == "controller") o.element = kControllerElement;
  return o;
}

ControllerSettings ReadControllerSettings(const mjModel* m, const std::string& model_path) {
  const int id = FindElement(m, model_path);
  if (id < 0) {
    throw ConfigError(ConfigMessage(model_path, kControllerElement, "", "", "is missing (add <custom><text name=\"biomorph:controller\" data=\"object=...\"/>)"));
  }
  const ConfigElement e(model_path, kControllerElement,
                        std::string(m->text_data + m->text_adr[id], m->text_size[id] > 0 ? m->text_size[id] - 1 : 0));
  e.CheckKeys({"object", "rate", "kp", "kv", "start", "duration", "translation", "axis", "angle_deg", "waypoints",
               "pose_file", "kappa", "beta", "jdot_step", "internal", "warm_start", "warm_start_order", "basis", "delay", "worker",
               "max_position_error", "max_orientation_error_deg", "allow_separation", "allow_slip"});
  ControllerSettings s;
  if (!e.Has("object")) e.Missing("object", "the manipulated body's name");
  s.object = e.Raw("object");
  // The valid ranges (README.md, "The controller's settings"): at most one update per physics step;
  // by default one update per step up to the struct's 1 kHz (500 Hz at MuJoCo's 2 ms timestep).
  const double max_rate = 1.0 / m->opt.timestep;
  s.rate = e.InRange("rate", std::min(s.rate, max_rate), 1.0, true, max_rate, true, "Hz (1 Hz to one update per timestep)");
  if (!e.Has("rate") && s.rate < 1.0) {
    e.Fail("rate", FormatNumber(s.rate) + " (the default, one update per timestep)",
           "is below 1 Hz (the timestep is longer than 1 s): give rate");
  }
  s.kp = e.InRange("kp", s.kp, 0.0, true, 1e8, true, "1/s^2");
  s.kv = e.InRange("kv", s.kv, 0.0, true, 1e5, true, "1/s");
  s.trajectory.start = e.InRange("start", s.trajectory.start, 0.0, true, 1e6, true, "s");
  s.trajectory.duration = e.InRange("duration", s.trajectory.duration, 0.0, false, 1e6, true, "s");
  s.trajectory.translation_W = Vector3(e, "translation", s.trajectory.translation_W, 10.0);
  s.trajectory.axis_B = Vector3(e, "axis", s.trajectory.axis_B, 1e6);
  if (s.trajectory.axis_B.norm() < 1e-12) e.Fail("axis", e.Raw("axis"), "must be a non-zero vector");
  s.trajectory.angle = e.InRange("angle_deg", 0.0, -360.0, true, 360.0, true, "deg") * M_PI / 180.0;
  s.waypoints = ReadWaypoints(e, model_path);
  s.kappa = e.InRange("kappa", s.kappa, 0.0, false, 1e6, true, "N");
  s.beta = e.InRange("beta", s.beta, 0.0, true, 1e3, true, "1/m");
  if (e.Has("jdot_step")) {
    e.Fail("jdot_step", e.Raw("jdot_step"), "is no longer read: J_c' q' is computed in closed form (remove the key)");
  }
  s.internal = e.Choice("internal", s.internal,
                        {{"optimize", InternalForceMode::kOptimize}, {"zero", InternalForceMode::kZero}});
  s.warm_start = e.Bool("warm_start", s.warm_start);
  s.warm_start_order = e.Choice("warm_start_order", s.warm_start_order, {{"0", 0}, {"1", 1}, {"2", 2}});
  s.basis = e.Choice("basis", s.basis, {{"orthonormal", InternalBasis::kOrthonormal}, {"banded", InternalBasis::kBanded}});
  s.delay = e.Choice("delay", s.delay, {{"none", CommandDelay::kNone}, {"period", CommandDelay::kPeriod}});
  s.worker = e.Bool("worker", s.worker);
  s.verdict.max_position_error = e.InRange("max_position_error", s.verdict.max_position_error, 0.0, false, 10.0, true, "m");
  s.verdict.max_orientation_error =
      e.InRange("max_orientation_error_deg", s.verdict.max_orientation_error * 180.0 / M_PI, 0.0, false, 180.0, true,
                "deg") * M_PI / 180.0;
  s.verdict.allow_separation = ContactList(e, "allow_separation", m);
  s.verdict.allow_slip = ContactList(e, "allow_slip", m);
  return s;
}

std::unique_ptr<ObjectTrajectory> MakeObjectTrajectory(const ControllerSettings& settings,
                                                       const RigidTransform& X_WO0) {
  if (settings.custom_trajectory) {
    std::unique_ptr<ObjectTrajectory> custom = settings.custom_trajectory(X_WO0);
    if (!custom) throw std::invalid_argument("the controller's custom_trajectory returned no trajectory");
    return custom;
  }
  if (!settings.waypoints.empty()) return std::make_unique<WaypointTrajectory>(X_WO0, settings.waypoints);
  return std::make_unique<MinimumJerkMove>(X_WO0, settings.trajectory);
}

}  // namespace biomorph
