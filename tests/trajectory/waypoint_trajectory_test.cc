// The waypoint trajectory (controller/trajectory/waypoint_trajectory.h): it passes through every
// waypoint, is continuous in position, velocity and acceleration there, its analytic derivatives
// agree with finite differences of the pose (within and across segments), a rotation about one
// axis stays the closed-form single-axis rotation, two waypoints at rest are the minimum-jerk
// move, it rests at both ends, the waypoint velocities follow the PCHIP rule, every invalid list
// is named, and Evaluate allocates nothing.
#include "controller/trajectory/waypoint_trajectory.h"

#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "plugin/geometry/se3.h"
#include "tests/malloc_counter.h"

namespace biomorph {
namespace {

constexpr double kDeg = M_PI / 180.0;

RigidTransform StartPose() {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Vec3(0.2, -0.5, 0.8).normalized()).toRotationMatrix();
  X.translation() = Vec3(0.1, -0.05, 0.2);
  return X;
}

Waypoint At(double t, const Vec3& p, const Vec3& r_deg) { return {t, p, r_deg * kDeg}; }

// A manipulation in 3D: lift, turn about changing axes, a hold (two equal waypoints), and back
// over one axis through more than 180 deg.
std::vector<Waypoint> Manipulation() {
  return {At(0.2, Vec3::Zero(), Vec3::Zero()),
          At(0.6, Vec3(0.003, 0.0, 0.002), Vec3(5, 0, 0)),
          At(1.0, Vec3(0.004, -0.002, 0.006), Vec3(15, 20, -10)),
          At(1.3, Vec3(0.004, -0.002, 0.006), Vec3(15, 20, -10)),
          At(1.7, Vec3(-0.002, 0.004, 0.001), Vec3(-40, 120, 60)),
          At(2.1, Vec3(0.0, 0.01, 0.0), Vec3(0, 190, 0))};
}

Mat3 WaypointRotation(const RigidTransform& X0, const Waypoint& w) { return X0.linear() * ExpSO3(w.r_O0O); }

// The reference's pose and its derivatives as one list, for the continuity checks.
struct Values {
  Vec3 p, v, a, w, dw;
  Mat3 R;
};
Values Of(const ObjectReference& r) { return {r.X_WO.translation(), r.v_W, r.a_W, r.w_B, r.dw_B, r.X_WO.linear()}; }

TEST(WaypointTrajectory, PassesThroughEveryWaypoint) {
  const RigidTransform X0 = StartPose();
  const std::vector<Waypoint> waypoints = Manipulation();
  const WaypointTrajectory trajectory(X0, waypoints);
  for (const Waypoint& w : waypoints) {
    const ObjectReference r = trajectory.Evaluate(w.t);
    EXPECT_LT((r.X_WO.translation() - (X0.translation() + w.p_O0O_W)).norm(), 1e-15) << "t = " << w.t;
    EXPECT_LT((r.X_WO.linear() - WaypointRotation(X0, w)).norm(), 1e-14) << "t = " << w.t;
  }
}

// Left and right limits agree: |x(t_k + h) - x(t_k - h)| <= K h for every quantity up to the
// accelerations, K a bound on the next derivative (the jerk is at most ~1e3 here), for steps
// down to 1e-8 s: a jump of 1e-4 in any of them fails.
TEST(WaypointTrajectory, ContinuousInPositionVelocityAndAccelerationAtTheWaypoints) {
  const WaypointTrajectory trajectory(StartPose(), Manipulation());
  constexpr double K = 1e4;
  for (const Waypoint& w : Manipulation()) {
    for (double h : {1e-4, 1e-6, 1e-8}) {
      const Values left = Of(trajectory.Evaluate(w.t - h)), right = Of(trajectory.Evaluate(w.t + h));
      const double bound = K * h;
      EXPECT_LT((right.p - left.p).norm(), bound) << "t = " << w.t << ", h = " << h;
      EXPECT_LT((right.R - left.R).norm(), bound) << "t = " << w.t << ", h = " << h;
      EXPECT_LT((right.v - left.v).norm(), bound) << "t = " << w.t << ", h = " << h;
      EXPECT_LT((right.w - left.w).norm(), bound) << "t = " << w.t << ", h = " << h;
      EXPECT_LT((right.a - left.a).norm(), bound) << "t = " << w.t << ", h = " << h;
      EXPECT_LT((right.dw - left.dw).norm(), bound) << "t = " << w.t << ", h = " << h;
    }
  }
}

// Central differences of the pose (v_W from p, w_B from R^T R', a_W and dw_B from the
// velocities, a_W also from the second difference of p). Within a segment they are O(h^2);
// across a waypoint the jerk may jump (the trajectory is C2), which costs the accelerations'
// differences O(h) (their tolerance there).
struct DifferenceCase {
  const char* sentence;
  bool at_waypoints;  // the times: the waypoints themselves, or points inside the segments
  double h, velocity_tolerance, acceleration_tolerance;
};
const DifferenceCase kDifferenceCases[] = {
    {"InsideTheSegments", false, 1e-5, 1e-7, 1e-6},
    {"AcrossTheWaypoints", true, 1e-6, 1e-7, 1e-3},
};

void PrintTo(const DifferenceCase& c, std::ostream* os) { *os << c.sentence; }

class WaypointDerivatives : public testing::TestWithParam<DifferenceCase> {};

TEST_P(WaypointDerivatives, AgreeWithFiniteDifferencesOfThePose) {
  const DifferenceCase& c = GetParam();
  const std::vector<Waypoint> waypoints = Manipulation();
  const WaypointTrajectory trajectory(StartPose(), waypoints);
  std::vector<double> times;
  for (size_t k = 0; k < waypoints.size(); ++k) {
    if (c.at_waypoints) {
      times.push_back(waypoints[k].t);
    } else if (k + 1 < waypoints.size()) {
      for (double f : {0.13, 0.5, 0.81}) times.push_back(waypoints[k].t + f * (waypoints[k + 1].t - waypoints[k].t));
    }
  }
  const double h = c.h;
  for (double t : times) {
    const ObjectReference r = trajectory.Evaluate(t);
    const ObjectReference rp = trajectory.Evaluate(t + h), rm = trajectory.Evaluate(t - h);
    const Vec3 v_fd = (rp.X_WO.translation() - rm.X_WO.translation()) / (2 * h);
    const Vec3 w_fd = Vee(r.X_WO.linear().transpose() * (rp.X_WO.linear() - rm.X_WO.linear()) / (2 * h));
    const Vec3 a_fd = (rp.v_W - rm.v_W) / (2 * h);
    const Vec3 a_fd2 = (rp.X_WO.translation() - 2 * r.X_WO.translation() + rm.X_WO.translation()) / (h * h);
    const Vec3 dw_fd = (rp.w_B - rm.w_B) / (2 * h);
    EXPECT_LT((r.v_W - v_fd).norm(), c.velocity_tolerance) << "t = " << t;
    EXPECT_LT((r.w_B - w_fd).norm(), c.velocity_tolerance) << "t = " << t;
    EXPECT_LT((r.a_W - a_fd).norm(), c.acceleration_tolerance) << "t = " << t;
    EXPECT_LT((r.a_W - a_fd2).norm(), 1e-3) << "t = " << t;
    EXPECT_LT((r.dw_B - dw_fd).norm(), c.acceleration_tolerance) << "t = " << t;
    EXPECT_LT((r.X_WO.linear().transpose() * r.X_WO.linear() - Mat3::Identity()).norm(), 1e-13);
  }
}

INSTANTIATE_TEST_SUITE_P(WaypointTrajectory, WaypointDerivatives, testing::ValuesIn(kDifferenceCases),
                         [](const auto& info) { return std::string(info.param.sentence); });

// Waypoints turning about one body axis n: every segment between waypoints at rest (a hold or a
// reversal stops the turn) is R0 Exp(theta(t) n) with theta = theta_k + (theta_k+1 - theta_k) H(tau),
// H the minimum-jerk blend, and its body angular velocity and acceleration are theta' n, theta'' n.
TEST(WaypointTrajectory, ASingleAxisTurnIsTheClosedFormRotation) {
  const Vec3 n = Vec3(1.0, -2.0, 0.5).normalized();
  const double angles[] = {0.0, 30.0 * kDeg, 30.0 * kDeg, -20.0 * kDeg};
  const double times[] = {0.2, 1.0, 1.4, 2.0};
  std::vector<Waypoint> waypoints;
  for (int k = 0; k < 4; ++k) waypoints.push_back({times[k], Vec3::Zero(), angles[k] * n});
  const RigidTransform X0 = StartPose();
  const WaypointTrajectory trajectory(X0, waypoints);
  for (int k = 0; k < 3; ++k) {
    const double T = times[k + 1] - times[k], delta = angles[k + 1] - angles[k];
    for (double u = 0.0; u <= 1.0; u += 0.05) {
      const double H = u * u * u * (10.0 - 15.0 * u + 6.0 * u * u), dH = 30.0 * u * u * (1.0 - u) * (1.0 - u) / T,
                   ddH = 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T);
      const ObjectReference r = trajectory.Evaluate(times[k] + u * T);
      const Mat3 R = X0.linear() * Eigen::AngleAxisd(angles[k] + delta * H, n).toRotationMatrix();
      EXPECT_LT((r.X_WO.linear() - R).norm(), 1e-13) << "segment " << k << ", u = " << u;
      EXPECT_LT((r.w_B - delta * dH * n).norm(), 1e-12) << "segment " << k << ", u = " << u;
      EXPECT_LT((r.dw_B - delta * ddH * n).norm(), 1e-10) << "segment " << k << ", u = " << u;
      EXPECT_LT((r.X_WO.translation() - X0.translation()).norm(), 1e-15);
    }
  }
  // Through a waypoint in mid-turn (0 -> 30 -> 50 deg) the velocity is not zero, and the rotation
  // stays about n: the axis is fixed in the world and the body angular velocity lies along it.
  waypoints = {{0.2, Vec3::Zero(), Vec3::Zero()}, {1.0, Vec3::Zero(), 30 * kDeg * n},
               {1.6, Vec3::Zero(), 50 * kDeg * n}};
  const WaypointTrajectory through(X0, waypoints);
  EXPECT_GT(through.Evaluate(1.0).w_B.norm(), 0.1);
  for (double t = 0.2; t <= 1.6; t += 0.05) {
    const ObjectReference r = through.Evaluate(t);
    EXPECT_LT((r.X_WO.linear() * n - X0.linear() * n).norm(), 1e-13) << "t = " << t;
    EXPECT_LT(r.w_B.cross(n).norm(), 1e-12) << "t = " << t;
    EXPECT_LT(r.dw_B.cross(n).norm(), 1e-11) << "t = " << t;
  }
}

// Two waypoints at rest are one rest-to-rest move: the same as the minimum-jerk move of the
// controller keys start, duration, translation, axis and angle_deg (computed independently).
TEST(WaypointTrajectory, TwoWaypointsAreTheMinimumJerkMove) {
  ObjectTrajectoryParameters move;
  move.start = 0.3;
  move.duration = 1.7;
  move.translation_W = Vec3(0.02, -0.01, 0.03);
  move.axis_B = Vec3(1.0, 2.0, -0.5).normalized();
  move.angle = 0.9;
  const RigidTransform X0 = StartPose();
  const MinimumJerkMove expected(X0, move);
  const WaypointTrajectory trajectory(
      X0, {{move.start, Vec3::Zero(), Vec3::Zero()},
           {move.start + move.duration, move.translation_W, move.angle * move.axis_B}});
  for (double t = 0.0; t < 2.5; t += 0.03) {
    const ObjectReference a = trajectory.Evaluate(t), b = expected.Evaluate(t);
    EXPECT_LT((a.X_WO.matrix() - b.X_WO.matrix()).norm(), 1e-14) << "t = " << t;
    EXPECT_LT((a.v_W - b.v_W).norm() + (a.a_W - b.a_W).norm(), 1e-13) << "t = " << t;
    EXPECT_LT((a.w_B - b.w_B).norm() + (a.dw_B - b.dw_B).norm(), 1e-12) << "t = " << t;
  }
}

TEST(WaypointTrajectory, RestsAtTheFirstAndTheLastWaypointAndHoldsBetweenEqualOnes) {
  const RigidTransform X0 = StartPose();
  const std::vector<Waypoint> waypoints = Manipulation();
  const WaypointTrajectory trajectory(X0, waypoints);
  auto expect_at_rest = [](const ObjectReference& r, const Vec3& p, const Mat3& R, double t) {
    EXPECT_LT((r.X_WO.translation() - p).norm(), 1e-15) << "t = " << t;
    EXPECT_LT((r.X_WO.linear() - R).norm(), 1e-14) << "t = " << t;
    EXPECT_EQ(r.v_W.norm() + r.w_B.norm() + r.a_W.norm() + r.dw_B.norm(), 0.0) << "t = " << t;
  };
  for (double t : {-1.0, 0.0, 0.2}) expect_at_rest(trajectory.Evaluate(t), X0.translation(), X0.linear(), t);
  const Waypoint& last = waypoints.back();
  for (double t : {last.t, last.t + 3.0}) {
    expect_at_rest(trajectory.Evaluate(t), X0.translation() + last.p_O0O_W, WaypointRotation(X0, last), t);
  }
  // Waypoints 3 and 4 (1.0 s and 1.3 s) are equal: the reference holds still between them.
  const Waypoint& hold = waypoints[2];
  for (double t = 1.0; t <= 1.3; t += 0.02) {
    const ObjectReference r = trajectory.Evaluate(t);
    EXPECT_LT((r.X_WO.translation() - (X0.translation() + hold.p_O0O_W)).norm(), 1e-15) << "t = " << t;
    EXPECT_LT((r.X_WO.linear() - WaypointRotation(X0, hold)).norm(), 1e-14) << "t = " << t;
    EXPECT_LT(r.v_W.norm() + r.w_B.norm() + r.a_W.norm() + r.dw_B.norm(), 1e-12) << "t = " << t;
  }
}

// The documented velocity rule at a waypoint: the harmonic mean of the neighbouring slopes for
// equal spacing (slopes 1 and 3 m/s: 1.5 m/s), the weighted one otherwise (slopes 1 and 3 over 1 s
// and 0.5 s: w1 = 2, w2 = 2.5, (w1 + w2) / (w1 / 1 + w2 / 3) = 27/17 m/s), zero where the
// slopes differ in sign (a turning point) or one of them is zero (a hold follows).
struct VelocityCase {
  const char* sentence;
  double h0, h1, s0, s1, expected;
};
const VelocityCase kVelocityCases[] = {
    {"EqualSpacingIsTheHarmonicMean", 1.0, 1.0, 1.0, 3.0, 1.5},
    {"UnequalSpacingIsTheWeightedHarmonicMean", 1.0, 0.5, 1.0, 3.0, 27.0 / 17.0},
    {"ATurningPointStops", 1.0, 1.0, 1.0, -2.0, 0.0},
    {"AHoldAfterStops", 1.0, 1.0, 2.0, 0.0, 0.0},
};

TEST(WaypointTrajectory, TheWaypointVelocityFollowsThePchipRule) {
  for (const VelocityCase& c : kVelocityCases) {
    SCOPED_TRACE(c.sentence);
    for (int i = 0; i < 6; ++i) {  // the rule is the same for each coordinate
      Vec6 unit = Vec6::Zero();
      unit(i) = 1e-3;  // 1 mm or 1 mrad per unit of slope
      const double t1 = 0.5 + c.h0, t2 = t1 + c.h1;
      const Vec6 c1 = c.s0 * c.h0 * unit, c2 = c1 + c.s1 * c.h1 * unit;
      const WaypointTrajectory trajectory(
          RigidTransform::Identity(),
          {{0.5, Vec3::Zero(), Vec3::Zero()}, {t1, c1.head<3>(), c1.tail<3>()}, {t2, c2.head<3>(), c2.tail<3>()}});
      const WaypointTrajectory::Coordinates q = trajectory.CoordinatesAt(t1);
      EXPECT_NEAR(q.dc(i), c.expected * 1e-3, 1e-15) << "coordinate " << i;
      EXPECT_NEAR(q.dc.norm(), std::abs(c.expected) * 1e-3, 1e-15) << "coordinate " << i;
      EXPECT_LT(q.ddc.norm(), 1e-12) << "zero acceleration at a waypoint";
    }
  }
}

struct ProblemCase {
  const char* sentence;
  std::vector<Waypoint> waypoints;
  int index;
  const char* problem;  // a part of the text
};

std::vector<ProblemCase> ProblemCases() {
  const Waypoint start{0.0, Vec3::Zero(), Vec3::Zero()};
  return {
      {"OneWaypointIsNotATrajectory", {start}, -1, "needs at least two waypoints"},
      {"TimesMustIncrease", {start, At(1, Vec3::Zero(), Vec3(1, 0, 0)), At(1, Vec3::Zero(), Vec3::Zero())}, 2,
       "has time 1 s, not after the previous waypoint's 1 s"},
      {"TimesMustNotGoBack", {start, At(1, Vec3::Zero(), Vec3::Zero()), At(0.5, Vec3::Zero(), Vec3::Zero())}, 2,
       "not after the previous waypoint's 1 s"},
      {"ANegativeTime", {At(-1, Vec3::Zero(), Vec3::Zero()), At(1, Vec3::Zero(), Vec3::Zero())}, 0, "negative time"},
      {"ANonFiniteValue", {start, At(1, Vec3(0, NAN, 0), Vec3::Zero())}, 1, "not finite"},
      {"AnInfiniteTime", {start, At(INFINITY, Vec3::Zero(), Vec3::Zero())}, 1, "not finite"},
      {"TheFirstIsTheStartPose", {At(0, Vec3(0.001, 0, 0), Vec3::Zero()), At(1, Vec3::Zero(), Vec3::Zero())}, 0,
       "must be the start pose"},
      {"TheFirstIsNotTurned", {At(0, Vec3::Zero(), Vec3(0, 0, 1)), At(1, Vec3::Zero(), Vec3::Zero())}, 0,
       "must be the start pose"},
      {"TooFar", {start, At(1, Vec3(0, 0, 11), Vec3::Zero())}, 1, "moves 11 m from the start pose (at most 10 m)"},
      {"TooMuchTurn", {start, At(1, Vec3::Zero(), Vec3(0, 0, 400))}, 1, "turns 400 deg from the start pose"},
  };
}

TEST(WaypointTrajectory, EveryInvalidListIsNamed) {
  for (const ProblemCase& c : ProblemCases()) {
    SCOPED_TRACE(c.sentence);
    const auto problem = FindWaypointProblem(c.waypoints);
    ASSERT_TRUE(problem.has_value());
    EXPECT_EQ(problem->index, c.index);
    EXPECT_NE(problem->problem.find(c.problem), std::string::npos) << problem->problem;
    EXPECT_THROW(WaypointTrajectory(StartPose(), c.waypoints), std::invalid_argument);
  }
  EXPECT_FALSE(FindWaypointProblem(Manipulation()).has_value());
}

// Orientations read as matrices get rotation vectors without a 2 pi jump: a turn about z through
// 180 deg continues to 190 deg (LogSO3 alone would give -170 deg).
TEST(WaypointTrajectory, RotationVectorsContinueThroughHalfATurn) {
  const Vec3 z = Vec3::UnitZ();
  const Vec3 r170 = RotationVectorNear(ExpSO3(170 * kDeg * z), Vec3::Zero());
  EXPECT_LT((r170 - 170 * kDeg * z).norm(), 1e-12);
  EXPECT_LT((RotationVectorNear(ExpSO3(190 * kDeg * z), r170) - 190 * kDeg * z).norm(), 1e-12);
  EXPECT_LT((RotationVectorNear(ExpSO3(190 * kDeg * z), Vec3::Zero()) + 170 * kDeg * z).norm(), 1e-12);
  EXPECT_LT((RotationVectorNear(Mat3::Identity(), 350 * kDeg * z) - 360 * kDeg * z).norm(), 1e-12);
}

TEST(WaypointTrajectory, EvaluateDoesNotAllocate) {
#ifdef BIOMORPH_NO_MALLOC_HOOK
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  const WaypointTrajectory trajectory(StartPose(), Manipulation());
  double sum = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (double t = 0.0; t < 2.5; t += 1e-3) sum += trajectory.Evaluate(t).w_B.norm();
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_GT(sum, 0.0);
#endif
}

}  // namespace
}  // namespace biomorph
