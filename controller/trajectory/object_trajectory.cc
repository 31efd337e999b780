#include "controller/trajectory/object_trajectory.h"

#include <algorithm>
#include <stdexcept>

#include "plugin/geometry/se3.h"

namespace biomorph {

MinimumJerkMove::MinimumJerkMove(const RigidTransform& X_WO_initial,
                                 const ObjectTrajectoryParameters& parameters)
    : X_WO0_(X_WO_initial), parameters_(parameters) {
  if (!(parameters_.duration > 0.0)) {
    throw std::invalid_argument("object trajectory: duration must be positive, got " +
                                std::to_string(parameters_.duration));
  }
  const double n = parameters_.axis_B.norm();
  if (n < 1e-12) {
    if (parameters_.angle != 0.0) {
      throw std::invalid_argument("object trajectory: rotation axis is zero but angle is not");
    }
    parameters_.axis_B = Vec3::UnitZ();
  } else {
    parameters_.axis_B /= n;
  }
}

MinimumJerkMove::Progress MinimumJerkMove::ProgressAt(double t) const {
  const double T = parameters_.duration;
  const double tau = (t - parameters_.start) / T;
  if (tau <= 0.0) return {0.0, 0.0, 0.0};
  if (tau >= 1.0) return {1.0, 0.0, 0.0};
  const double t2 = tau * tau, t3 = t2 * tau;
  return {t3 * (10.0 - 15.0 * tau + 6.0 * t2), 30.0 * t2 * (1.0 - tau) * (1.0 - tau) / T,
          60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau) / (T * T)};
}

ObjectReference MinimumJerkMove::Evaluate(double t) const {
  const Progress s = ProgressAt(t);
  const ObjectTrajectoryParameters& p = parameters_;
  ObjectReference ref;
  ref.X_WO.translation() = X_WO0_.translation() + s.s * p.translation_W;
  ref.X_WO.linear() = X_WO0_.linear() * ExpSO3(s.s * p.angle * p.axis_B);
  ref.v_W = s.ds * p.translation_W;
  ref.a_W = s.dds * p.translation_W;
  // R^T R' = (angle s') axis^: the body angular velocity keeps the body-fixed axis.
  ref.w_B = s.ds * p.angle * p.axis_B;
  ref.dw_B = s.dds * p.angle * p.axis_B;
  return ref;
}

}  // namespace biomorph
