// The object's reference trajectory theta_o^r(t) (thesis 3.2): a smooth rest-to-rest motion that
// translates the object by a vector and turns it about a body-fixed axis, with analytic first and
// second derivatives. The progress s(t) is the minimum-jerk blend 10 tau^3 - 15 tau^4 + 6 tau^5,
// tau = (t - start) / duration clamped to [0, 1], so velocity and acceleration vanish at both ends.
//   p(t) = p0 + s(t) translation_W
//   R(t) = R0 Exp(s(t) angle axis_B)         (axis_B: unit axis in the object's body frame)
// Velocities are given the way MuJoCo's free joint takes them: the linear velocity of the body
// origin in world coordinates and the angular velocity in body coordinates.
#pragma once

#include "plugin/geometry/types.h"

namespace biomorph {

struct ObjectReference {
  RigidTransform X_WO = RigidTransform::Identity();  // pose
  Vec3 v_W = Vec3::Zero();   // linear velocity of the origin, world
  Vec3 w_B = Vec3::Zero();   // angular velocity, body frame
  Vec3 a_W = Vec3::Zero();   // linear acceleration, world
  Vec3 dw_B = Vec3::Zero();  // angular acceleration, body frame
};

struct ObjectTrajectoryParameters {
  double start = 0.5;        // s
  double duration = 2.0;     // s, > 0
  Vec3 translation_W = Vec3::Zero();  // m
  Vec3 axis_B = Vec3::UnitZ();        // unit (normalised by the constructor)
  double angle = 0.0;                 // rad
};

class ObjectTrajectory {
 public:
  // Throws std::invalid_argument for a non-positive duration or a zero axis with a non-zero angle.
  ObjectTrajectory(const RigidTransform& X_WO_initial, const ObjectTrajectoryParameters& parameters);

  ObjectReference Evaluate(double t) const;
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
