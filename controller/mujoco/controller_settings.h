// The controller's configuration, read from the model's `biomorph:controller` custom text element
// (every key, its unit and default: README.md, "The controller's settings"), with defaults for
// every key but `object`.
#pragma once

#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

#include "controller/trajectory/object_trajectory.h"
#include "controller/trajectory/waypoint_trajectory.h"

namespace biomorph {

enum class InternalForceMode {
  kOptimize,  // y* from the barrier optimizer (the thesis's controller)
  kZero,      // y = 0: the particular solution alone (for the checks that must fail)
};

// The basis of the internal forces the barrier optimizer works in (the same forces either way;
// controller/distribution/force_distribution.h).
enum class InternalBasis {
  kOrthonormal,  // E^T Kbar^-1 E = I, dense rows
  kBanded,       // each finger's rows in a few columns (falls back to kOrthonormal where it cannot)
};

// When the command computed from the state at t takes effect.
enum class CommandDelay {
  kNone,    // at t (the thesis's loop, Fig. 3.2: the update is instantaneous)
  kPeriod,  // at the next update, t + 1/rate: the update of the state at t runs while the physics
            // steps on to t + 1/rate (on a background thread when `worker`), and the controller
            // predicts the object's pose error and the tendon lengths to t + 1/rate
};

// The name of the model's custom text element that configures the controller.
inline constexpr const char* kControllerElement = "biomorph:controller";

// What a run must keep to pass (the verdict of `biomorph simulate`, controller/mujoco/run_checks.h).
// Every plant bound (each contact's f_min, f_max and friction cone, each tendon's t_min and t_max)
// is always checked; these are the rest.
struct VerdictSettings {
  double max_position_error = 1e-3;                    // m, peak |p - p_r| over the run
  double max_orientation_error = 2.0 * M_PI / 180.0;  // rad (key in degrees), peak angle of R_r^T R
  std::vector<std::string> allow_separation;  // contacts that may open (unilateral ones), or {"all"}
  std::vector<std::string> allow_slip;        // contacts that may slip (slip=true ones), or {"all"}
};

struct ControllerSettings {
  std::string object;           // the manipulated object's body name (a free body)
  double rate = 1000.0;         // control updates per simulated second (Hz)
  double kp = 900.0;            // object pose gain (1/s^2): natural frequency 30 rad/s
  double kv = 60.0;             // object velocity gain (1/s): critically damped with kp
  // The object's reference, one of three (MakeObjectTrajectory): the minimum-jerk move (keys start,
  // duration, translation, axis, angle_deg), the waypoints (keys waypoints or pose_file), or a C++
  // caller's own trajectory.
  ObjectTrajectoryParameters trajectory;
  std::vector<Waypoint> waypoints;            // not empty: the reference instead of the move
  // Set: the reference instead of both (never read from the model); called when the controller is
  // made (with the identity, to check it) and at every Reset (with the object's pose).
  ObjectTrajectoryFactory custom_trajectory;
  InternalForceMode internal = InternalForceMode::kOptimize;
  double kappa = 0.5;           // barrier margin (N)
  double beta = 0.0;            // torsional coefficient of the friction constraint (1/m)
  bool warm_start = true;
  // The warm start's extrapolation of the last updates' internal forces (InternalForceHistory,
  // controller/optimizer/warm_start.h): 0 the last update's, 1 linear from the last two, 2
  // quadratic from the last three.
  int warm_start_order = 2;
  InternalBasis basis = InternalBasis::kOrthonormal;
  CommandDelay delay = CommandDelay::kNone;
  bool worker = true;           // use a background thread: with delay = period for the update's
                                // distribution beside the physics, with delay = none for the rest
                                // of its reference beside its factorisation (false: all on the calling
                                // thread; the same numbers, no overlap)
  VerdictSettings verdict;
};

// True when m has a biomorph:controller element. Any other custom element whose name starts with
// "biomorph" (any case: a misspelling, or the 2.2.2-era biomorph:contact:... elements) throws
// ConfigError naming it, with a suggestion.
bool HasControllerConfig(const mjModel* m, const std::string& model_path = "");
// Reads and validates the element (ConfigError names the model file, element, field and value).
// A relative pose_file is read from the model file's folder.
ControllerSettings ReadControllerSettings(const mjModel* m, const std::string& model_path);

struct ConfigOverride;  // plugin/mujoco/model_loader.h
// One "ELEMENT.KEY=VALUE" override (ParseConfigOverride, plugin/mujoco/model_loader.h), with the
// element `controller` standing for the biomorph:controller element. Throws ConfigError.
ConfigOverride ParseSettingOverride(const std::string& text);

// The reference the settings choose (custom_trajectory, else the waypoints, else the move),
// starting at the object's pose X_WO0. Throws std::invalid_argument if custom_trajectory makes none.
std::unique_ptr<ObjectTrajectory> MakeObjectTrajectory(const ControllerSettings& settings,
                                                       const RigidTransform& X_WO0);

}  // namespace biomorph
