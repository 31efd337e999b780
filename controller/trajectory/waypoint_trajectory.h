// The object's reference through waypoints: poses at given times, relative to the object's pose
// X_WO0 at reset, interpolated smoothly in position and orientation (C2: continuous velocity,
// angular velocity and both accelerations), at rest at the first and the last waypoint.
//
// Each waypoint k gives a time t_k, the displacement p_k = p_O0O_W of the object's origin from its
// start position (world frame) and the rotation vector r_k = r_O0O of its orientation relative to
// the start orientation (start body frame): R_WO(t_k) = R_WO0 Exp(r_k). The six coordinates
// c = (p, r) are interpolated component by component by quintic Hermite segments:
//   c(t) = c_k + (c_k+1 - c_k) H(tau) + h (v_k G0(tau) + v_k+1 G1(tau)),  tau = (t - t_k) / h,
//   H = 10 tau^3 - 15 tau^4 + 6 tau^5 (the minimum-jerk blend), G0 = tau - 6 tau^3 + 8 tau^4 - 3 tau^5,
//   G1 = -4 tau^3 + 7 tau^4 - 3 tau^5,  h = t_k+1 - t_k,
// which meet c_k with velocity v_k and zero acceleration at every waypoint. The waypoint velocities
// follow the PCHIP rule (Fritsch-Butland weighted harmonic mean of the two adjacent slopes s, zero
// where the slopes differ in sign or one is zero; zero at the first and last waypoint):
//   v_k = (w1 + w2) / (w1 / s_k-1 + w2 / s_k),  w1 = 2 h_k + h_k-1,  w2 = h_k + 2 h_k-1.
// So a segment between two equal waypoints holds still, a segment between two waypoints at rest is
// exactly the minimum-jerk move, and a rotation whose waypoints share one axis stays about it.
// The pose and its derivatives:
//   p(t) = p0 + c_p,  v_W = c_p',  a_W = c_p''
//   R(t) = R0 Exp(c_r),  w_B = J_r(c_r) c_r',  dw_B = J_r(c_r) c_r'' + (d/dt J_r(c_r)) c_r'
// with J_r the right Jacobian of SO(3) (Exp(r + d) = Exp(r) Exp(J_r(r) d + O(d^2))).
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "controller/trajectory/object_trajectory.h"

namespace biomorph {

struct Waypoint {
  double t = 0.0;                // s
  Vec3 p_O0O_W = Vec3::Zero();   // displacement of the origin from the start pose, world (m)
  Vec3 r_O0O = Vec3::Zero();     // rotation vector of R_WO0^T R_WO, start body frame (rad)
};

// The largest displacement (m) and rotation (rad) of a waypoint from the start pose.
inline constexpr double kMaxWaypointDisplacement = 10.0;
inline constexpr double kMaxWaypointRotation = 2.0 * M_PI;

// The first waypoint that is not valid, and why ("time 0.5 is not after the previous 0.5"): at
// least two waypoints, finite values, times >= 0 and increasing, the first at the start pose, |p|
// and |r| within the bounds above. nullopt: all are valid.
struct WaypointProblem {
  int index;  // 0-based; -1 for the list as a whole
  std::string problem;
};
std::optional<WaypointProblem> FindWaypointProblem(const std::vector<Waypoint>& waypoints);

// The rotation vector of R (rad) nearest r_near among the equivalent ones (axis n, angle theta +
// 2 pi m): a sequence of orientations read as rotation matrices or quaternions gets rotation
// vectors without a jump of 2 pi.
Vec3 RotationVectorNear(const Mat3& R, const Vec3& r_near);

class WaypointTrajectory final : public ObjectTrajectory {
 public:
  // Throws std::invalid_argument with FindWaypointProblem's text when the waypoints are not valid.
  WaypointTrajectory(const RigidTransform& X_WO0, const std::vector<Waypoint>& waypoints);

  ObjectReference Evaluate(double t) const override;

  // The interpolated coordinates c = (p, r) and their first two time derivatives at t.
  struct Coordinates {
    Vec6 c, dc, ddc;
  };
  Coordinates CoordinatesAt(double t) const;

 private:
  RigidTransform X_WO0_;
  std::vector<double> t_;
  std::vector<Vec6> c_, v_;  // coordinates and velocities at the waypoints
};

}  // namespace biomorph
