// The manipulation checks on the default hand: the plant's own forces stay inside every bound over a
// whole manipulation, with the default pipelined loop and with the thesis's instantaneous one; the
// same holds with the plugin's unilateral and slip options on; and the checks can fail: without
// the optimizer (internal forces zero) a bound is violated.
#include <cstdio>

#include "tests/control/hand_scenario.h"

namespace biomorph {
namespace {

// The object moves 5 mm up and turns 10 deg between t = 0.5 s and 3.0 s (models/hand3.xml,
// biomorph:controller); 3.5 s are simulated.
constexpr double kDuration = 3.5;
// No transient is excluded: the model starts in static equilibrium with the controller's first
// request (its contacts and tendons carry that request as preload, models/hand3_preload.json), so
// every bound and the tracking error are checked from the first control step on.
constexpr double kTransient = 0.0;
// Tracking bounds. The error is a lag that follows the reference velocity (it peaks mid-motion,
// 0.09 mm and 0.31 deg with kp = 1600, kv = 80 and delay=none; 0.11 mm and 0.40 deg with the
// default delay=period, whose prediction makes up for most of the extra period) and scales like 1/kp (measured with dt = 1e-4 s:
// kp = 400: 0.34 mm, 1.27 deg; 900: 0.17 mm, 0.62 deg; 1600: 0.10 mm, 0.36 deg): the computed
// torque treats the hand as rigid, and the
// object (80 g, I = 2.5e-5 kg m^2) is light against the grasp's internal forces, so ~1e-4 N m of
// unmodelled torque from the compliant contacts (the pad's torsion spring is 0.02 N m/rad) costs
// I kp e, i.e. tenths of a degree. The bounds leave a factor of ~3 over the measured peaks.
constexpr double kPositionBound = 0.3e-3;   // m
constexpr double kOrientationBound = 1.0;   // deg

void Print(const char* name, const ScenarioResult& r) {
  std::printf(
      "[%s] %d control updates over %.3f s; worst contact margin %+.4f N (%s); worst tendon margin %+.4f N (%s); "
      "separations %d; max tracking error after %.1f s: %.4f mm, %.4f deg; infeasible updates %d\n",
      name, r.updates, r.simulated, r.worst_contact, r.worst_contact_where.c_str(), r.worst_tendon,
      r.worst_tendon_where.c_str(), r.separations, kTransient, r.max_position_error_after_transient * 1e3,
      r.max_orientation_error_after_transient * 180.0 / M_PI, r.infeasible_updates);
}

// The checks on one run: no NaN, the whole duration, every plant bound at every control
// step, no separation, the tracking bounds.
void ExpectEveryBoundAndTheTracking(const ScenarioResult& r) {
  EXPECT_FALSE(r.non_finite);
  EXPECT_NEAR(r.simulated, kDuration, 1e-6);
  EXPECT_GE(r.worst_contact, 0.0) << r.worst_contact_where;
  EXPECT_GE(r.worst_tendon, 0.0) << r.worst_tendon_where;
  EXPECT_EQ(r.separations, 0);
  EXPECT_LT(r.max_position_error_after_transient, kPositionBound);
  EXPECT_LT(r.max_orientation_error_after_transient * 180.0 / M_PI, kOrientationBound);
}

TEST(HandManipulation, PlantForcesStayWithinEveryBound) {
  const ScenarioResult r = RunHandScenario(HandModelPath(), kDuration, kTransient);
  Print("bilateral", r);
  ExpectEveryBoundAndTheTracking(r);
}

TEST(HandManipulation, HoldsWithUnilateralAndSlipContacts) {
  int edited = 0;
  const std::string path = EditedHandModel("unilateral_slip", [&edited](std::string xml) {
    int slips = 0;
    xml = ReplaceAll(xml, "<config key=\"slip\" value=\"false\"/>", "<config key=\"slip\" value=\"true\"/>", &slips);
    xml = ReplaceAll(xml, "<config key=\"unilateral\" value=\"false\"/>", "<config key=\"unilateral\" value=\"true\"/>",
                     &edited);
    edited = std::min(edited, slips);
    return xml;
  });
  ASSERT_EQ(edited, 12) << "every contact of the hand gets both options";
  const RemoveOnExit cleanup{path};
  const ScenarioResult r = RunHandScenario(path, kDuration, kTransient);
  Print("unilateral+slip", r);
  ExpectEveryBoundAndTheTracking(r);
}

// The default hand runs the pipelined loop (delay=period: each command applies one period after
// the state it was computed from); the thesis's instantaneous loop passes the same checks.
TEST(HandManipulation, TheInstantaneousLoopStaysWithinEveryBound) {
  const ScenarioResult r = RunHandScenario(HandModelPath(), kDuration, kTransient, [](ControllerSettings& s) {
    s.delay = CommandDelay::kNone;
  });
  Print("delay=none", r);
  ExpectEveryBoundAndTheTracking(r);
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
