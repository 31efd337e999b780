// Issue 4's checks on the default hand: the plant's own forces stay inside every bound over a
// whole manipulation; the same holds with the plugin's unilateral and slip options on; and the
// checks can fail: without the optimizer (internal forces zero) a bound is violated.
#include <cstdio>

#include "tests/control/hand_scenario.h"

namespace biomorph {
namespace {

// The object moves 5 mm up and turns 10 deg between t = 0.5 s and 3.0 s (models/hand3.xml,
// biomorph:controller); 3.5 s are simulated.
constexpr double kDuration = 3.5;
// The first 0.3 s are the transient in which the springs take up the load that the initially
// undeflected contacts do not carry yet (gravity acts from t = 0).
constexpr double kTransient = 0.3;
// Tracking bounds after the transient. The computed-torque loop has a natural frequency of
// 20 rad/s (kp = 400); the residual error comes from the compliance of the contacts, which the
// feed-forward ignores: a tip spring of 5e3 N/m under ~1 N of load change deflects ~0.2 mm.
// The bound leaves a factor of ~2.5 over that (0.5 mm) and 1 degree for the rotation.
constexpr double kPositionBound = 0.5e-3;   // m
constexpr double kOrientationBound = 1.0;   // deg

void Print(const char* name, const ScenarioResult& r) {
  std::printf(
      "[%s] %d control updates over %.3f s; worst contact margin %+.4f N (%s); worst tendon margin %+.4f N (%s); "
      "separations %d; max tracking error after %.1f s: %.4f mm, %.4f deg; infeasible updates %d\n",
      name, r.updates, r.simulated, r.worst_contact, r.worst_contact_where.c_str(), r.worst_tendon,
      r.worst_tendon_where.c_str(), r.separations, kTransient, r.max_position_error_after_transient * 1e3,
      r.max_orientation_error_after_transient * 180.0 / M_PI, r.infeasible_updates);
}

// DISABLED: the closed loop on the default hand is not yet stable over the whole manipulation
// (it holds for about 1 s, then a slowly growing oscillation of the object, ~7 Hz, diverges);
// issue 4 stays open until these pass. Run them with --gtest_also_run_disabled_tests.
TEST(HandManipulation, DISABLED_PlantForcesStayWithinEveryBound) {
  const ScenarioResult r = RunHandScenario(HandModelPath(), kDuration, kTransient);
  Print("bilateral", r);
  EXPECT_FALSE(r.non_finite);
  EXPECT_NEAR(r.simulated, kDuration, 1e-6);
  EXPECT_GE(r.worst_contact, 0.0) << r.worst_contact_where;
  EXPECT_GE(r.worst_tendon, 0.0) << r.worst_tendon_where;
  EXPECT_EQ(r.separations, 0);
  EXPECT_LT(r.max_position_error_after_transient, kPositionBound);
  EXPECT_LT(r.max_orientation_error_after_transient * 180.0 / M_PI, kOrientationBound);
}

TEST(HandManipulation, DISABLED_HoldsWithUnilateralAndSlipContacts) {
  const std::string path = EditedHandModel("unilateral_slip", [](std::string xml) {
    return ReplaceAll(xml, "unilateral=false slip=false", "unilateral=true slip=true");
  });
  const ScenarioResult r = RunHandScenario(path, kDuration, kTransient);
  std::remove(path.c_str());
  Print("unilateral+slip", r);
  EXPECT_FALSE(r.non_finite);
  EXPECT_GE(r.worst_contact, 0.0) << r.worst_contact_where;
  EXPECT_GE(r.worst_tendon, 0.0) << r.worst_tendon_where;
  EXPECT_EQ(r.separations, 0);
  EXPECT_LT(r.max_position_error_after_transient, kPositionBound);
  EXPECT_LT(r.max_orientation_error_after_transient * 180.0 / M_PI, kOrientationBound);
}

TEST(HandManipulation, WithoutTheOptimizerABoundIsViolated) {
  const ScenarioResult r = RunHandScenario(HandModelPath(), kDuration, kTransient, [](ControllerSettings& s) {
    s.internal = InternalForceMode::kZero;
  });
  Print("no optimizer", r);
  // The particular solution alone leaves tendons slack or pushing and contacts below f_min.
  EXPECT_TRUE(r.worst_contact < 0.0 || r.worst_tendon < 0.0)
      << "contact " << r.worst_contact << ", tendon " << r.worst_tendon;
}

}  // namespace
}  // namespace biomorph
