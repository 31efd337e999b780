// The preloaded contact's share of what the springs' linearization leaves explicit (plugin/README.md,
// "Integration"): a ball rolling in a valley, held there by its weight through the turning normal.
//
// A 30 g ball (radius r = 2 cm) rests on top of a spool (the saddle surface, r(v) = r_c + a v^2,
// lying along world x, its waist at x = 0) on slides x, z and a hinge about y, so it rolls along the
// spool's valley, whose profile has the radius of curvature rho = 1 / (2a) = r + 1 mm at the
// bottom. The contact carries the weight as its preload (no normal transient). Rolling in the
// valley is a pendulum of length rho - r with the rolling inertia 7/5 m:
//   omega^2 = (5/7) g / (rho - r),  h* = 2 / omega = 23.9 ms.
// Its restoring force is the normal force turning with the contact normal, which is not in the
// implicit system (the rolling motion has no relative velocity at the contact, J v = 0): MuJoCo's
// semi-implicit Euler integrates it explicitly, with its edge at h*, while the contact's own
// springs (normal 1e5 N/m on 30 g, explicit edge 1.1 ms) are held by the implicit system. Set
// rolling at the bottom at 1e-8 m/s (amplitude v0 / omega = 1.2e-10 m, linear), under `implicit`:
// within the explicit scheme's invariant bound at 0.25 and 0.95 h*, and at 1.05 h* x_{n+1} / x_n
// tends to the scheme's root -1.8773.
// Not asserted here, measured and explained in plugin/README.md: a narrow band around omega h = 1
// (0.485-0.515 h*) where the rolling mode meets the stiff modes as the velocity form slows them
// (omega' h just below 1) and resonates to a ~30 um limit cycle; and backward_euler's slow growth
// from ~0.3 h* on.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::Num;

constexpr double kBall = 0.02, kWaist = 0.03, kGap = 1e-3, kMass = 0.03, kGravity = 9.81, kSpeed = 1e-8;

double Omega() { return std::sqrt(5.0 / 7.0 * kGravity / kGap); }
double Edge() { return 2.0 / Omega(); }

std::string SceneXml(double h) {
  const double a = 1.0 / (2.0 * (kBall + kGap));  // rho = 1 / (2a) = r + gap
  return "<mujoco model=\"valley\"><option timestep=\"" + Num(h) + "\" integrator=\"Euler\" gravity=\"0 0 -" +
         Num(kGravity) + "\"/><worldbody>"
         "<geom name=\"spool\" type=\"cylinder\" size=\"" + Num(kWaist) + " 0.05\" quat=\"0.7071067811865476 0 "
         "0.7071067811865476 0\" contype=\"0\" conaffinity=\"0\"/>"
         "<body name=\"ball\" pos=\"0 0 " + Num(kWaist + kBall) + "\">"
         "<joint name=\"x\" type=\"slide\" axis=\"1 0 0\"/><joint name=\"z\" type=\"slide\" axis=\"0 0 1\"/>"
         "<joint name=\"ry\" type=\"hinge\" axis=\"0 1 0\"/>"
         "<geom name=\"ball\" type=\"sphere\" size=\"" + Num(kBall) + "\" mass=\"" + Num(kMass) +
         "\" contype=\"0\" conaffinity=\"0\"/></body></worldbody>"
         "<extension><plugin plugin=\"biomorph.contact\"><instance name=\"ball_spool\">"
         "<config key=\"geom1\" value=\"spool\"/><config key=\"geom2\" value=\"ball\"/>"
         "<config key=\"surface1\" value=\"saddle\"/><config key=\"params1\" value=\"" + Num(kWaist) + "," + Num(a) +
         ",0.1\"/>"
         "<config key=\"stiffness\" value=\"1e5,0.05\"/><config key=\"damping\" value=\"5,1e-4\"/>"
         "<config key=\"preload\" value=\"0,0," + Num(kMass * kGravity) + ",0\"/>"
         "</instance></plugin></extension></mujoco>";
}

struct ValleyRun {
  std::vector<double> x;  // the ball's x after each step
  double peak = 0.0;
  bool finite = true;
};

ValleyRun Roll(double h, int steps) {
  const std::string path = test::WriteModel("valley_" + Num(h) + ".xml", SceneXml(h));
  ModelPtr model = LoadModel(path);
  DataPtr data = MakeData(model.get());
  mjModel* m = model.get();
  mjData* d = data.get();
  d->qvel[0] = kSpeed;          // rolling at the bottom: the contact point at rest,
  d->qvel[2] = kSpeed / kBall;  // v_x - w_y r = 0
  ValleyRun run;
  for (int i = 0; i < steps && run.finite; ++i) {
    mj_step(m, d);
    run.finite = std::isfinite(d->qpos[0]) && std::abs(d->qpos[0]) < kGap;
    run.x.push_back(d->qpos[0]);
    run.peak = std::max(run.peak, std::abs(d->qpos[0]));
  }
  return run;
}

TEST(RollingValleyEdge, ABallRollingInAValleyStaysWithinTheExplicitBoundBelowTheEdgeAndGrowsByItsRootAbove) {
  for (double factor : {0.25, 0.95}) {
    const double a = std::pow(2.0 * factor, 2);  // (omega h)^2
    const ValleyRun run = Roll(factor * Edge(), 4000);
    ASSERT_TRUE(run.finite) << factor;
    // The explicit scheme from x = 0 at speed v0 stays within (v0 / omega) / sqrt(1 - (omega h)^2 / 4);
    // 2 % for the contact's compliance and the profile's curvature beyond the bottom (measured 0.4 %
    // at 0.95 h*, 0.9 % at 0.25 h*).
    EXPECT_LE(run.peak, kSpeed / Omega() / std::sqrt(1.0 - a / 4.0) * 1.02) << factor << " h*: " << run.peak;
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
