// The preloaded contact's share of what the springs' linearization leaves explicit (plugin/README.md,
// "Integration"): a ball rolling in a valley, held there by its weight through the turning normal.
//
// The scene (tests/plugin/rolling_valley_scene.h): a 30 g ball rolling in a spool's valley on its
// weight, carried as the contact's preload; omega^2 = (5/7) g / (rho - r), h* = 2 / omega = 23.9 ms.
// Its restoring force is the normal force turning with the contact normal, which is not in the
// implicit system (the rolling motion has no relative velocity at the contact, J v = 0): MuJoCo's
// semi-implicit Euler integrates it explicitly, with its edge at h*, while the contact's own
// springs (normal 1e5 N/m on 30 g, explicit edge 1.1 ms) are held by the implicit system. Set
// rolling at the bottom at 1e-8 m/s (amplitude v0 / omega = 1.2e-10 m, linear), under `implicit`:
// within the explicit scheme's invariant bound at 0.25 and 0.95 h*, and at 1.05 h* x_{n+1} / x_n
// tends to the scheme's root -1.8773.
// Not asserted here, measured by bench/plugin/rolling_valley_sweep.cc and explained in
// plugin/README.md: a band around omega h = 1 where the rolling mode meets the stiff modes as the
// velocity form slows them (omega' h just below 1), narrow at this stiffness and wide for a softer
// contact; and backward_euler's growth, which rises with h.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"
#include "tests/plugin/rolling_valley_scene.h"

namespace biomorph {
namespace {

using test::Num;
using test::valley::Edge;
using test::valley::ExplicitBound;
using ValleyRun = test::valley::Run;  // (Run alone would name the test fixture's member)

ValleyRun Roll(double h, int steps) {
  return test::valley::Roll(test::WriteModel("valley_" + Num(h) + ".xml", test::valley::SceneXml(h)), steps);
}

TEST(RollingValleyEdge, ABallRollingInAValleyStaysWithinTheExplicitBoundBelowTheEdgeAndGrowsByItsRootAbove) {
  for (double factor : {0.25, 0.95}) {
    const ValleyRun run = Roll(factor * Edge(), 4000);
    ASSERT_TRUE(run.finite) << factor;
    // Within the explicit scheme's bound; 2 % for the contact's compliance and the profile's
    // curvature beyond the bottom (measured 0.4 % at 0.95 h*, 0.9 % at 0.25 h*).
    EXPECT_LE(run.peak, ExplicitBound(factor * Edge()) * 1.02) << factor << " h*: " << run.peak;
  }
  const double a = std::pow(2.0 * 1.05, 2);
  const double root = -(a - 2.0 + std::sqrt((a - 2.0) * (a - 2.0) - 4.0)) / 2.0;
  const ValleyRun above = Roll(1.05 * Edge(), 40);
  ASSERT_GE(above.x.size(), 15u);
  // Steps 8..14: the decaying root's share is gone and x is still far below the 1 mm gap.
  for (int n = 8; n < 14; ++n) {
    EXPECT_NEAR(above.x[n + 1] / above.x[n], root, 2e-3 * std::abs(root)) << "step " << n;
  }
  EXPECT_LT(std::abs(above.x[14]), 1e-5);
}

}  // namespace
}  // namespace biomorph
