// The object's reference trajectory theta_o^r(t) (thesis 3.2, eqs. 3.10-3.11): the pose the
// controller drives the object to, with the velocities and accelerations its computed-torque law
// (eq. 3.17) feeds forward. ObjectTrajectory is the interface the controller takes; it starts at
// the object's pose at reset (ObjectTrajectoryFactory gets that pose). Two implementations ship:
//   MinimumJerkMove (below)   one rest-to-rest move: a translation and a turn about a body axis
//   WaypointTrajectory        poses at given times, interpolated (waypoint_trajectory.h)
// Velocities are given the way MuJoCo's free joint takes them: the linear velocity of the body
// origin in world coordinates and the angular velocity in body coordinates.
#pragma once

#include <functional>
#include <memory>

#include "plugin/geometry/types.h"

namespace biomorph {

struct ObjectReference {
  RigidTransform X_WO = RigidTransform::Identity();  // pose
  Vec3 v_W = Vec3::Zero();   // linear velocity of the origin, world
  Vec3 w_B = Vec3::Zero();   // angular velocity, body frame (R^T R' = w_B^)
  Vec3 a_W = Vec3::Zero();   // linear acceleration, world
  Vec3 dw_B = Vec3::Zero();  // angular acceleration, body frame (the time derivative of w_B)
};

class ObjectTrajectory {
 public:
  virtual ~ObjectTrajectory() = default;
  // The reference at simulated time t (s), for every t (before the motion it holds its first
  // pose). Runs on the per-step path, on the control update's thread (a background thread with
  // delay=period): it must not allocate, throw or return a non-finite value.
  virtual ObjectReference Evaluate(double t) const = 0;
};

// Makes a trajectory that starts at the object's pose X_WO0 at reset.
using ObjectTrajectoryFactory = std::function<std::unique_ptr<ObjectTrajectory>(const RigidTransform& X_WO0)>;

// The minimum-jerk move's parameters (the controller keys start, duration, translation, axis,
// angle_deg).
struct ObjectTrajectoryParameters {
  double start = 0.5;        // s
  double duration = 2.0;     // s, > 0
  Vec3 translation_W = Vec3::Zero();  // m
  Vec3 axis_B = Vec3::UnitZ();        // unit (normalised by the constructor)
  double angle = 0.0;                 // rad
};

// A smooth rest-to-rest motion that translates the object by a vector and turns it about a
// body-fixed axis. The progress s(t) is the minimum-jerk blend 10 tau^3 - 15 tau^4 + 6 tau^5,
// tau = (t - start) / duration clamped to [0, 1], so velocity and acceleration vanish at both ends.
//   p(t) = p0 + s(t) translation_W
//   R(t) = R0 Exp(s(t) angle axis_B)         (axis_B: unit axis in the object's body frame)
class MinimumJerkMove final : public ObjectTrajectory {
 public:
  // Throws std::invalid_argument for a non-positive duration or a zero axis with a non-zero angle.
  MinimumJerkMove(const RigidTransform& X_WO_initial, const ObjectTrajectoryParameters& parameters);

  ObjectReference Evaluate(double t) const override;
  const ObjectTrajectoryParameters& parameters() const { return parameters_; }

  // The minimum-jerk progress and its first two time derivatives.
  struct Progress {
    double s, ds, dds;
  };
  Progress ProgressAt(double t) const;

 private:
  RigidTransform X_WO0_;
  ObjectTrajectoryParameters parameters_;
};

}  // namespace biomorph
