// Runs the default three-finger hand (models/hand3.xml) in closed loop and records what the
// manipulation checks need: the plant's own force margins at every control step, separations, NaN,
// and the object's tracking error.
#pragma once

#include <cstdio>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_controller.h"
#include "controller/mujoco/plant_monitor.h"
#include "plugin/mujoco/config.h"
#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {

inline std::string HandModelPath() { return std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml"; }

// The hand model text with `edit` applied, written next to the original (so relative asset paths
// still resolve) under a unique name; returns the path.
inline std::string EditedHandModel(const std::string& tag, const std::function<std::string(std::string)>& edit) {
  std::ifstream in(HandModelPath());
  std::stringstream text;
  text << in.rdbuf();
  const std::string path = std::string(BIOMORPH_MODEL_DIR) + "/.hand3_" + tag + "_" + std::to_string(::getpid()) + ".xml";
  std::ofstream(path) << edit(text.str());
  return path;
}

// The HandController's refusal of `settings` on m: its message (a test failure, and "", when it
// takes them).
inline std::string ControllerRefusal(const mjModel* m, const ControllerSettings& settings, const std::string& path) {
  try {
    HandController controller(m, settings, path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  ADD_FAILURE() << "the controller took object \"" << settings.object << "\" of " << path;
  return "";
}

// Removes an edited model file when it goes out of scope (also when a test throws).
struct RemoveOnExit {
  std::string path;
  ~RemoveOnExit() { std::remove(path.c_str()); }
};

// s with every `from` replaced by `to`; *replaced (if given) counts them.
inline std::string ReplaceAll(std::string s, const std::string& from, const std::string& to, int* replaced = nullptr) {
  if (replaced) *replaced = 0;
  for (size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
    if (replaced) ++*replaced;
  }
  return s;
}

// The settings read from the model with `tweak` (if any) applied.
inline ControllerSettings TweakedSettings(const mjModel* m, const std::string& path,
                                          const std::function<void(ControllerSettings&)>& tweak) {
  ControllerSettings settings = ReadControllerSettings(m, path);
  if (tweak) tweak(settings);
  return settings;
}

// A model with the plugin and its controller (its settings read from the model, then `tweak`ed if
// given), at its initial state: mj_forward done and the controller reset there (nothing updated yet).
struct HandAtStart {
  explicit HandAtStart(const std::string& path, const std::function<void(ControllerSettings&)>& tweak = {})
      : model(LoadModel(path)),
        m(model.get()),
        controller(m, TweakedSettings(m, path, tweak), path),
        data(MakeData(m)),
        d(data.get()) {
    mj_forward(m, d);
    controller.Reset(d);
  }
  HandAtStart(const HandAtStart&) = delete;
  HandAtStart& operator=(const HandAtStart&) = delete;

  ModelPtr model;
  const mjModel* m;
  HandController controller;
  DataPtr data;
  mjData* d;
};

struct ScenarioResult {
  double worst_contact = 0.0, worst_tendon = 0.0;
  std::string worst_contact_where, worst_tendon_where;
  int separations = 0;
  bool non_finite = false;
  double max_position_error_after_transient = 0.0;     // m
  double max_orientation_error_after_transient = 0.0;  // rad
  int updates = 0;
  int infeasible_updates = 0;
  long newton_iterations = 0;  // the barrier optimizer's, summed over the updates
  double simulated = 0.0;
};

// Simulates `duration` seconds; observes the plant after every control update from t >= observe_from.
inline ScenarioResult RunHandScenario(const std::string& path, double duration, double transient,
                                      const std::function<void(ControllerSettings&)>& tweak = {}) {
  ModelPtr model = LoadModel(path);
  const mjModel* m = model.get();
  ControllerSettings settings = ReadControllerSettings(m, path);
  if (tweak) tweak(settings);
  HandController controller(m, settings, path);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);
  controller.Reset(d);
  PlantMonitor monitor(m, d);
  ScenarioResult r;
  const long steps = std::lround(duration / m->opt.timestep);
  int last_update = 0;
  for (long i = 0; i < steps; ++i) {
    controller.Step(m, d);
    const ControlReport& report = controller.report();
    if (report.updates != last_update) {  // a control step happened during this step
      last_update = report.updates;
      monitor.Observe(m, d);
      if (report.commanded_margin < 0.0) ++r.infeasible_updates;
      r.newton_iterations += report.iterations;
      if (d->time >= transient) {
        r.max_position_error_after_transient = std::max(r.max_position_error_after_transient, report.position_error);
        r.max_orientation_error_after_transient =
            std::max(r.max_orientation_error_after_transient, report.orientation_error);
      }
    }
    if (monitor.non_finite()) break;
  }
  r.worst_contact = monitor.worst_contact().value;
  r.worst_contact_where = monitor.worst_contact().where + " at t = " + std::to_string(monitor.worst_contact().time);
  r.worst_tendon = monitor.worst_tendon().value;
  r.worst_tendon_where = monitor.worst_tendon().where + " at t = " + std::to_string(monitor.worst_tendon().time);
  r.separations = monitor.separations();
  r.non_finite = monitor.non_finite();
  r.updates = controller.report().updates;
  r.simulated = d->time;
  return r;
}

}  // namespace biomorph
