#include "controller/trajectory/waypoint_trajectory.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "plugin/geometry/se3.h"

namespace biomorph {
namespace {

std::string Number(double x) {
  std::ostringstream out;
  out.precision(6);
  out << x;
  return out.str();
}

// The coefficients of the right Jacobian J_r(r) = I - a K + b K^2 (K = r^, theta = |r|) and of its
// derivative: a = (1 - cos theta) / theta^2, b = (theta - sin theta) / theta^3, and a' / theta,
// b' / theta (d/dt a = (a' / theta) (r . r'), likewise b). Below theta = 0.2 their Taylor series
// (to theta^8: truncation < 1e-16) replace the closed forms, which cancel there.
struct JacobianCoefficients {
  double a, b, da, db;
};
JacobianCoefficients Coefficients(double theta) {
  const double t2 = theta * theta;
  if (theta < 0.2) {
    const double t4 = t2 * t2, t6 = t4 * t2, t8 = t4 * t4;
    return {0.5 - t2 / 24.0 + t4 / 720.0 - t6 / 40320.0 + t8 / 3628800.0,
            1.0 / 6.0 - t2 / 120.0 + t4 / 5040.0 - t6 / 362880.0 + t8 / 39916800.0,
            -1.0 / 12.0 + t2 / 180.0 - t4 / 6720.0 + t6 / 453600.0 - t8 / 47900160.0,
            -1.0 / 60.0 + t2 / 1260.0 - t4 / 60480.0 + t6 / 4989600.0 - t8 / 622702080.0};
  }
  const double s = std::sin(theta), c = std::cos(theta), t4 = t2 * t2;
  return {(1.0 - c) / t2, (theta - s) / (t2 * theta), (theta * s + 2.0 * c - 2.0) / t4,
          (3.0 * s - theta * c - 2.0 * theta) / (t4 * theta)};
}

// The PCHIP velocity at a waypoint between the slopes s0 (before, over h0) and s1 (after, over h1).
double PchipVelocity(double s0, double s1, double h0, double h1) {
  if (!(s0 * s1 > 0.0)) return 0.0;
  const double w1 = 2.0 * h1 + h0, w2 = h1 + 2.0 * h0;
  return (w1 + w2) / (w1 / s0 + w2 / s1);
}

}  // namespace

std::optional<WaypointProblem> FindWaypointProblem(const std::vector<Waypoint>& waypoints) {
  if (waypoints.size() < 2) {
    return WaypointProblem{-1, "needs at least two waypoints (the start pose and one more), got " +
                                   std::to_string(waypoints.size())};
  }
  for (size_t k = 0; k < waypoints.size(); ++k) {
    const Waypoint& w = waypoints[k];
    const int i = static_cast<int>(k);
    if (!std::isfinite(w.t) || !w.p_O0O_W.allFinite() || !w.r_O0O.allFinite()) {
      return WaypointProblem{i, "has a value that is not finite"};
    }
    if (w.t < 0.0) return WaypointProblem{i, "has a negative time (" + Number(w.t) + " s)"};
    if (k > 0 && !(w.t > waypoints[k - 1].t)) {
      return WaypointProblem{i, "has time " + Number(w.t) + " s, not after the previous waypoint's " +
                                    Number(waypoints[k - 1].t) + " s (times must increase)"};
    }
    if (k == 0 && (w.p_O0O_W.norm() > 1e-12 || w.r_O0O.norm() > 1e-12)) {
      return WaypointProblem{i, "must be the start pose (zero displacement and rotation): the reference starts at "
                                "the object's pose at reset"};
    }
    if (w.p_O0O_W.norm() > kMaxWaypointDisplacement) {
      return WaypointProblem{i, "moves " + Number(w.p_O0O_W.norm()) + " m from the start pose (at most " +
                                    Number(kMaxWaypointDisplacement) + " m)"};
    }
    if (w.r_O0O.norm() > kMaxWaypointRotation) {
      return WaypointProblem{i, "turns " + Number(w.r_O0O.norm() * 180.0 / M_PI) +
                                    " deg from the start pose (at most 360 deg)"};
    }
  }
  return std::nullopt;
}

Vec3 RotationVectorNear(const Mat3& R, const Vec3& r_near) {
  const Vec3 r = LogSO3(R);
  const double theta = r.norm();
  // The identity: every 2 pi m n; the one along r_near is the nearest.
  const Vec3 n = theta > 1e-12 ? Vec3(r / theta)
                               : (r_near.norm() > 1e-12 ? Vec3(r_near.normalized()) : Vec3::UnitZ());
  Vec3 best = r;
  for (int m = -2; m <= 2; ++m) {
    const Vec3 candidate = (theta + 2.0 * M_PI * m) * n;
    if ((candidate - r_near).norm() < (best - r_near).norm()) best = candidate;
  }
  return best;
}

WaypointTrajectory::WaypointTrajectory(const RigidTransform& X_WO0, const std::vector<Waypoint>& waypoints)
    : X_WO0_(X_WO0) {
  if (const auto problem = FindWaypointProblem(waypoints)) {
    const std::string which = problem->index < 0 ? "" : "waypoint " + std::to_string(problem->index) + " ";
    throw std::invalid_argument("waypoint trajectory: " + which + problem->problem);
  }
  const size_t n = waypoints.size();
  for (const Waypoint& w : waypoints) {
    t_.push_back(w.t);
    Vec6 c;
    c << w.p_O0O_W, w.r_O0O;
    c_.push_back(c);
  }
  v_.assign(n, Vec6::Zero());  // at rest at the first and the last waypoint
  for (size_t k = 1; k + 1 < n; ++k) {
    const double h0 = t_[k] - t_[k - 1], h1 = t_[k + 1] - t_[k];
    for (int i = 0; i < 6; ++i) {
      v_[k](i) = PchipVelocity((c_[k](i) - c_[k - 1](i)) / h0, (c_[k + 1](i) - c_[k](i)) / h1, h0, h1);
    }
  }
}

WaypointTrajectory::Coordinates WaypointTrajectory::CoordinatesAt(double t) const {
  if (!(t > t_.front())) return {c_.front(), Vec6::Zero(), Vec6::Zero()};
  if (t >= t_.back()) return {c_.back(), Vec6::Zero(), Vec6::Zero()};
  const size_t k = static_cast<size_t>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  const double h = t_[k + 1] - t_[k];
  const double u = (t - t_[k]) / h, u2 = u * u, u3 = u2 * u, u4 = u2 * u2, u5 = u4 * u;
  // The blend H and the velocity shapes G0, G1 with their first two derivatives in u.
  const double H = 10.0 * u3 - 15.0 * u4 + 6.0 * u5, dH = 30.0 * u2 * (1.0 - u) * (1.0 - u),
               ddH = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u);
  const double G0 = u - 6.0 * u3 + 8.0 * u4 - 3.0 * u5, dG0 = 1.0 - 18.0 * u2 + 32.0 * u3 - 15.0 * u4,
               ddG0 = -36.0 * u + 96.0 * u2 - 60.0 * u3;
  const double G1 = -4.0 * u3 + 7.0 * u4 - 3.0 * u5, dG1 = -12.0 * u2 + 28.0 * u3 - 15.0 * u4,
               ddG1 = -24.0 * u + 84.0 * u2 - 60.0 * u3;
  const Vec6 delta = c_[k + 1] - c_[k];
  Coordinates out;
  out.c = c_[k] + H * delta + h * (G0 * v_[k] + G1 * v_[k + 1]);
  out.dc = (dH / h) * delta + dG0 * v_[k] + dG1 * v_[k + 1];
  out.ddc = (ddH / (h * h)) * delta + (ddG0 * v_[k] + ddG1 * v_[k + 1]) / h;
  return out;
}

ObjectReference WaypointTrajectory::Evaluate(double t) const {
  const Coordinates q = CoordinatesAt(t);
  const Vec3 r = q.c.tail<3>(), dr = q.dc.tail<3>(), ddr = q.ddc.tail<3>();
  ObjectReference ref;
  ref.X_WO.translation() = X_WO0_.translation() + q.c.head<3>();
  ref.X_WO.linear() = X_WO0_.linear() * ExpSO3(r);
  ref.v_W = q.dc.head<3>();
  ref.a_W = q.ddc.head<3>();
  // w_B = J_r(r) r' and dw_B = J_r r'' + J_r' r' with J_r = I - a K + b K^2 (K = r^), so
  // J_r' = -(a'/theta)(r.r') K - a K' + (b'/theta)(r.r') K^2 + b (K' K + K K').
  const JacobianCoefficients j = Coefficients(r.norm());
  const Mat3 K = Hat(r), dK = Hat(dr);
  const Mat3 J_r = Mat3::Identity() - j.a * K + j.b * K * K;
  const double rdr = r.dot(dr);
  const Mat3 dJ_r = -j.da * rdr * K - j.a * dK + j.db * rdr * K * K + j.b * (dK * K + K * dK);
  ref.w_B = J_r * dr;
  ref.dw_B = J_r * ddr + dJ_r * dr;
  return ref;
}

}  // namespace biomorph
