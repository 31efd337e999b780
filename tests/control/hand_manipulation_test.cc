// The manipulation checks on the default hand: the plant's own forces stay inside every bound over a
// whole manipulation, with the default pipelined loop and with the thesis's instantaneous one; the
// same holds with the plugin's unilateral and slip options on; the extrapolated warm start takes
// about one Newton step per update for the same forces; and the checks can fail: without the
// optimizer (internal forces zero) a bound is violated.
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
// The error is a lag that follows the reference velocity (it peaks mid-motion) and scales like
// 1/kp (measured with dt = 1e-4 s: kp = 400: 0.34 mm, 1.27 deg; 900: 0.17 mm, 0.62 deg; 1600:
// 0.10 mm, 0.36 deg): the computed torque treats the hand as rigid, and the object (80 g,
// I = 2.5e-5 kg m^2) is light against the grasp's internal forces, so ~1e-4 N m of unmodelled
// torque from the compliant contacts (the pad's torsion spring is 0.02 N m/rad) costs I kp e, i.e.
// tenths of a degree. The pipelined loop's prediction makes up for most of its extra period.
//
// What the runs measure (kp = 3200, kv = 113.1), and the bounds: kHeadroom over each, so that a
// tracking error 1.5 times the measured one, or a plant margin down by a third (a regression of
// half the margin), fails. The smallest contact margin is the fingertips' friction margin in the
// first milliseconds (the preloaded grasp), the smallest tendon margin a dip extensor's lower
// bound as the motion starts (t ~ 0.54 s).
constexpr double kHeadroom = 1.5;
struct Measured {
  double position_mm, orientation_deg;  // peak tracking error
  double contact_margin, tendon_margin;  // smallest plant margins (N)
};
// Measured at the model's dt = 2e-3 s with the implicit springs (plugin/README.md,
// "Integration"); at dt = 1e-3 s, 1 kHz and kp = 1600 the tracking was 0.1559 mm, 0.5113 deg
// (pipelined) and 0.1383 mm, 0.4514 deg (instantaneous); with the explicit springs at dt = 2e-4 s
// and kp = 1600, 0.1144 mm, 0.3955 deg and 0.0898 mm, 0.3111 deg; the margins the same.
constexpr Measured kPipelined{0.1519, 0.4969, 1.1322, 1.0710};     // delay=period, the default
constexpr Measured kInstantaneous{0.1364, 0.4447, 1.1322, 1.0710};  // delay=none
// With unilateral and slipping contacts the run measures the same (no contact opens or leaves its
// cone).
constexpr Measured kUnilateralSlip = kPipelined;

void Print(const char* name, const ScenarioResult& r) {
  std::printf(
      "[%s] %d control updates over %.3f s; worst contact margin %+.4f N (%s); worst tendon margin %+.4f N (%s); "
      "separations %d; max tracking error after %.1f s: %.4f mm, %.4f deg; infeasible updates %d\n",
      name, r.updates, r.simulated, r.worst_contact, r.worst_contact_where.c_str(), r.worst_tendon,
      r.worst_tendon_where.c_str(), r.separations, kTransient, r.max_position_error_after_transient * 1e3,
      r.max_orientation_error_after_transient * 180.0 / M_PI, r.infeasible_updates);
}

// The checks on one run: no NaN, the whole duration, every plant bound at every control step
// with a margin, no separation, the tracking bounds.
void ExpectEveryBoundAndTheTracking(const ScenarioResult& r, const Measured& measured) {
  EXPECT_FALSE(r.non_finite);
  EXPECT_NEAR(r.simulated, kDuration, 1e-6);
  EXPECT_GE(r.worst_contact, measured.contact_margin / kHeadroom) << r.worst_contact_where;
  EXPECT_GE(r.worst_tendon, measured.tendon_margin / kHeadroom) << r.worst_tendon_where;
  EXPECT_EQ(r.separations, 0);
  EXPECT_EQ(r.infeasible_updates, 0);
  EXPECT_LT(r.max_position_error_after_transient * 1e3, measured.position_mm * kHeadroom);
  EXPECT_LT(r.max_orientation_error_after_transient * 180.0 / M_PI, measured.orientation_deg * kHeadroom);
}

TEST(HandManipulation, PlantForcesStayWithinEveryBound) {
  const ScenarioResult r = RunHandScenario(HandModelPath(), kDuration, kTransient);
  Print("bilateral", r);
  ExpectEveryBoundAndTheTracking(r, kPipelined);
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
  ExpectEveryBoundAndTheTracking(r, kUnilateralSlip);
}

// The default hand runs the pipelined loop (delay=period: each command applies one period after
// the state it was computed from); the thesis's instantaneous loop passes the same checks.
TEST(HandManipulation, TheInstantaneousLoopStaysWithinEveryBound) {
  const ScenarioResult r = RunHandScenario(HandModelPath(), kDuration, kTransient, [](ControllerSettings& s) {
    s.delay = CommandDelay::kNone;
  });
  Print("delay=none", r);
  ExpectEveryBoundAndTheTracking(r, kInstantaneous);
}

// The warm start extrapolated from the last three updates (warm_start_order=2, the default) lands
// so near each update's minimiser that the optimizer's first Newton step meets its tolerance:
// over the whole manipulation it takes about one step per update, against about two and a quarter
// from the last update's forces (order 0; measured 1.01 and 2.23), and the plant sees the same
// forces (its margins and tracking the same to 1e-6 N and 1e-6 mm / deg).
TEST(HandManipulation, TheExtrapolatedWarmStartTakesAboutOneNewtonStepPerUpdate) {
  const ScenarioResult quadratic = RunHandScenario(HandModelPath(), kDuration, kTransient);
  const ScenarioResult last = RunHandScenario(HandModelPath(), kDuration, kTransient, [](ControllerSettings& s) {
    s.warm_start_order = 0;
  });
  Print("warm start quadratic", quadratic);
  Print("warm start last", last);
  ASSERT_GT(quadratic.updates, 1000);
  ASSERT_EQ(quadratic.updates, last.updates);
  const double per_update_quadratic = static_cast<double>(quadratic.newton_iterations) / quadratic.updates;
  const double per_update_last = static_cast<double>(last.newton_iterations) / last.updates;
  std::printf("Newton steps per update: %.3f (quadratic), %.3f (last)\n", per_update_quadratic, per_update_last);
  EXPECT_LT(per_update_quadratic, 1.2);
  EXPECT_GT(per_update_last, 1.8);
  EXPECT_NEAR(quadratic.worst_contact, last.worst_contact, 1e-6);
  EXPECT_NEAR(quadratic.worst_tendon, last.worst_tendon, 1e-6);
  EXPECT_NEAR(quadratic.max_position_error_after_transient * 1e3, last.max_position_error_after_transient * 1e3, 1e-6);
  EXPECT_NEAR(quadratic.max_orientation_error_after_transient * 180.0 / M_PI,
              last.max_orientation_error_after_transient * 180.0 / M_PI, 1e-6);
  ExpectEveryBoundAndTheTracking(quadratic, kPipelined);
}

TEST(HandManipulation, WithoutTheOptimizerABoundIsViolated) {
  const ScenarioResult r = RunHandScenario(HandModelPath(), kDuration, kTransient, [](ControllerSettings& s) {
    s.internal = InternalForceMode::kZero;
  });
  Print("no optimizer", r);
  // The particular solution alone leaves tendons slack or pushing and contacts below f_min: the
  // grasp falls apart (measured: diverged at 0.27 s, margins -3.5e3 N and -7.1e3 N).
  EXPECT_TRUE(r.worst_contact < 0.0 || r.worst_tendon < 0.0)
      << "contact " << r.worst_contact << ", tendon " << r.worst_tendon;
}

}  // namespace
}  // namespace biomorph
