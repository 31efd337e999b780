#include "controller/mujoco/controller_settings.h"

#include <cmath>
#include <vector>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/config_element.h"

namespace biomorph {
namespace {


// A number of the element (fallback when absent) that must be above min (or at least min).
double Number(const ConfigElement& e, const std::string& key, double fallback, double min, bool min_inclusive) {
  if (!e.Has(key)) return fallback;
  const double x = e.Scalar(key);
  if (min_inclusive ? x < min : x <= min) {
    e.Fail(key, e.Raw(key), std::string("must be ") + (min_inclusive ? ">= " : "> ") + std::to_string(min));
  }
  return x;
}

Vec3 Vector3(const ConfigElement& e, const std::string& key, const Vec3& fallback) {
  if (!e.Has(key)) return fallback;
  const std::vector<double> v = e.Vector(key, 3, "three comma-separated numbers");
  return Vec3(v[0], v[1], v[2]);
}

int FindElement(const mjModel* m) {
  for (int i = 0; i < m->ntext; ++i) {
    if (std::string(m->names + m->name_textadr[i]) == kControllerElement) return i;
  }
  return -1;
}

}  // namespace

bool HasControllerConfig(const mjModel* m) { return FindElement(m) >= 0; }

ControllerSettings ReadControllerSettings(const mjModel* m, const std::string& model_path) {
  const int id = FindElement(m);
  if (id < 0) {
    throw ConfigError(ConfigMessage(model_path, kControllerElement, "", "", "is missing (add <custom><text name=\"biomorph:controller\" data=\"object=...\"/>)"));
  }
  const ConfigElement e(model_path, kControllerElement,
                        std::string(m->text_data + m->text_adr[id], m->text_size[id] > 0 ? m->text_size[id] - 1 : 0));
  e.CheckKeys({"object", "rate", "kp", "kv", "start", "duration", "translation", "axis", "angle_deg", "kappa",
               "beta", "jdot_step", "internal", "warm_start", "delay", "worker"});
  ControllerSettings s;
  if (!e.Has("object")) e.Missing("object", "the manipulated body's name");
  s.object = e.Raw("object");
  s.rate = Number(e, "rate", s.rate, 0.0, false);
  s.kp = Number(e, "kp", s.kp, 0.0, true);
  s.kv = Number(e, "kv", s.kv, 0.0, true);
  s.trajectory.start = Number(e, "start", s.trajectory.start, 0.0, true);
  s.trajectory.duration = Number(e, "duration", s.trajectory.duration, 0.0, false);
  s.trajectory.translation_W = Vector3(e, "translation", s.trajectory.translation_W);
  s.trajectory.axis_B = Vector3(e, "axis", s.trajectory.axis_B);
  if (s.trajectory.axis_B.norm() < 1e-12) e.Fail("axis", e.Raw("axis"), "must be a non-zero vector");
  s.trajectory.angle = Number(e, "angle_deg", 0.0, -INFINITY, true) * M_PI / 180.0;
  s.kappa = Number(e, "kappa", s.kappa, 0.0, false);
  s.beta = Number(e, "beta", s.beta, 0.0, true);
  s.jdot_step = Number(e, "jdot_step", s.jdot_step, 0.0, false);
  s.internal = e.Choice("internal", s.internal,
                        {{"optimize", InternalForceMode::kOptimize}, {"zero", InternalForceMode::kZero}});
  s.warm_start = e.Bool("warm_start", s.warm_start);
  s.delay = e.Choice("delay", s.delay, {{"none", CommandDelay::kNone}, {"period", CommandDelay::kPeriod}});
  s.worker = e.Bool("worker", s.worker);
  return s;
}

}  // namespace biomorph
