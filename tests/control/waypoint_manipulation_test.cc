// Manipulations from configuration on the default hand (models/hand3.xml): a waypoint list in the
// controller element, and a C++ caller's own trajectory (a circle), run in closed loop with every
// plant bound kept at every control step and the object tracked within a stated bound; the loop
// with waypoints allocates nothing once running.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "controller/trajectory/object_trajectory.h"
#include "tests/control/hand_scenario.h"
#include "tests/malloc_counter.h"

namespace biomorph {
namespace {

// The model's minimum-jerk move, replaced by the waypoints below.
constexpr const char* kMoveKeys = "start=0.5 duration=2.5 translation=0,0,0.005 axis=0,0,1 angle_deg=10";
// Hold to 0.3 s; lift 3 mm by 0.9 s; lift 1.5 mm more while turning 5 deg about the vertical by
// 1.5 s; lift 1.5 mm more by 2.1 s. The lift passes the middle waypoints moving (5, 2.5 mm/s
// slopes: the PCHIP velocities are not zero there), the turn starts and stops at them.
constexpr const char* kWaypoints =
    "waypoints=0.3,0,0,0,0,0,0;0.9,0,0,0.003,0,0,0;1.5,0,0,0.0045,0,0,5;2.1,0,0,0.006,0,0,5";
constexpr double kWaypointRun = 2.3;  // s

// A horizontal circle of radius rho through the start position, once around with minimum-jerk
// progress phi(t) = 2 pi s((t - start) / duration); the orientation holds.
//   p = p0 + rho (cos phi - 1, sin phi, 0),  v = rho phi' (-sin phi, cos phi, 0),
//   a = rho phi'' (-sin phi, cos phi, 0) - rho phi'^2 (cos phi, sin phi, 0)
class Circle final : public ObjectTrajectory {
 public:
  Circle(const RigidTransform& X_WO0, double rho, double start, double duration)
      : X_WO0_(X_WO0), rho_(rho), start_(start), duration_(duration) {}
  ObjectReference Evaluate(double t) const override {
    const double u = std::clamp((t - start_) / duration_, 0.0, 1.0), T = duration_;
    const double phi = 2.0 * M_PI * u * u * u * (10.0 - 15.0 * u + 6.0 * u * u);
    const double dphi = 2.0 * M_PI * 30.0 * u * u * (1.0 - u) * (1.0 - u) / T;
    const double ddphi = 2.0 * M_PI * 60.0 * u * (1.0 - u) * (1.0 - 2.0 * u) / (T * T);
    const Vec3 radial(std::cos(phi), std::sin(phi), 0.0), tangent(-std::sin(phi), std::cos(phi), 0.0);
    ObjectReference r;
    r.X_WO = X_WO0_;
    r.X_WO.translation() += rho_ * (radial - Vec3::UnitX());
    r.v_W = rho_ * dphi * tangent;
    r.a_W = rho_ * (ddphi * tangent - dphi * dphi * radial);
    return r;
  }

 private:
  RigidTransform X_WO0_;
  double rho_, start_, duration_;
};
constexpr double kCircleRadius = 0.0015, kCircleStart = 0.3, kCircleDuration = 1.6;  // m, s, s
constexpr double kCircleRun = 2.1;                                                  // s

// The plant margins must stay >= 0 at every control step (measured: the smallest contact margin
// 1.13 N and tendon margin 1.07 N for the waypoints, as for the model's own move; 1.00 N and 0.99 N
// for the circle). The tracking bounds are kHeadroom over the measured peak errors (the model's
// dt = 2e-3 s, 500 Hz and kp = 3200 with the implicit springs, and delay=period; at 1e-3 s, 1 kHz
// and kp = 1600 they were 0.1206 mm, 0.5471 deg and 0.4168 mm, 1.4550 deg, at the explicit springs'
// 2e-4 s 0.0840 mm, 0.5208 deg and 0.3844 mm, 1.3898 deg), as in hand_manipulation_test.cc (the
// circle's reference holds the orientation: its orientation error is all the loop's).
constexpr double kHeadroom = 1.5;
constexpr double kWaypointPositionMm = 0.1201, kWaypointOrientationDeg = 0.5397;  // measured
constexpr double kCirclePositionMm = 0.3292, kCircleOrientationDeg = 1.1288;      // measured

void Print(const char* name, const ScenarioResult& r) {
  std::printf(
      "[%s] %d control updates over %.3f s; worst contact margin %+.4f N (%s); worst tendon margin %+.4f N (%s); "
      "separations %d; max tracking error: %.4f mm, %.4f deg; infeasible updates %d\n",
      name, r.updates, r.simulated, r.worst_contact, r.worst_contact_where.c_str(), r.worst_tendon,
      r.worst_tendon_where.c_str(), r.separations, r.max_position_error_after_transient * 1e3,
      r.max_orientation_error_after_transient * 180.0 / M_PI, r.infeasible_updates);
}

void ExpectEveryBoundKeptAndTracked(const ScenarioResult& r, double duration, double position_mm,
                                    double orientation_deg) {
  EXPECT_FALSE(r.non_finite);
  EXPECT_NEAR(r.simulated, duration, 1e-6);
  EXPECT_GE(r.worst_contact, 0.0) << r.worst_contact_where;
  EXPECT_GE(r.worst_tendon, 0.0) << r.worst_tendon_where;
  EXPECT_EQ(r.separations, 0);
  EXPECT_EQ(r.infeasible_updates, 0);
  EXPECT_LT(r.max_position_error_after_transient * 1e3, position_mm * kHeadroom);
  EXPECT_LT(r.max_orientation_error_after_transient * 180.0 / M_PI, orientation_deg * kHeadroom);
}

TEST(WaypointManipulation, TheDefaultHandFollowsWaypointsFromItsControllerElement) {
  int replaced = 0;
  const std::string path = EditedHandModel("waypoints", [&replaced](const std::string& xml) {
    return ReplaceAll(xml, kMoveKeys, kWaypoints, &replaced);
  });
  const RemoveOnExit cleanup{path};
  ASSERT_EQ(replaced, 1) << "models/hand3.xml's controller element has changed";
  {
    ModelPtr model = LoadModel(path);
    ASSERT_EQ(ReadControllerSettings(model.get(), path).waypoints.size(), 4u);
  }
  const ScenarioResult r = RunHandScenario(path, kWaypointRun, 0.0);
  Print("waypoints", r);
  ExpectEveryBoundKeptAndTracked(r, kWaypointRun, kWaypointPositionMm, kWaypointOrientationDeg);
}

// As controller_no_allocation_test.cc for the model's own move: every malloc of the process
// counted over 100 control updates in mid-motion (the pipelined loop and its worker).
TEST(WaypointManipulation, TheWaypointLoopDoesNotAllocate) {
#ifdef BIOMORPH_NO_MALLOC_HOOK
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  const std::string path = EditedHandModel("waypoints_allocation", [](const std::string& xml) {
    return ReplaceAll(xml, kMoveKeys, kWaypoints);
  });
  const RemoveOnExit cleanup{path};
  HandAtStart hand(path);
  ASSERT_FALSE(hand.controller.settings().waypoints.empty());
  while (hand.d->time < 0.8) hand.controller.Step(hand.m, hand.d);  // lifting, past a waypoint next
  const int before = hand.controller.report().updates;
  g_allocations = 0;
  g_counting = true;
  const long steps = 100 * std::lround(1e-3 / hand.m->opt.timestep);  // 100 updates of 1 ms
  for (long i = 0; i < steps; ++i) hand.controller.Step(hand.m, hand.d);
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_EQ(hand.controller.report().updates - before, 100);
#endif
}

TEST(WaypointManipulation, TheDefaultHandFollowsACallersOwnTrajectory) {
  const ScenarioResult r = RunHandScenario(HandModelPath(), kCircleRun, 0.0, [](ControllerSettings& s) {
    s.custom_trajectory = [](const RigidTransform& X_WO0) {
      return std::make_unique<Circle>(X_WO0, kCircleRadius, kCircleStart, kCircleDuration);
    };
  });
  Print("circle", r);
  ExpectEveryBoundKeptAndTracked(r, kCircleRun, kCirclePositionMm, kCircleOrientationDeg);
}

}  // namespace
}  // namespace biomorph
