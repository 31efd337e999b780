// A ball rolling on a turntable (a rolling contact on a turning surface), against the closed form.
//
// A uniform ball (mass m, radius R, I = 2/5 m R^2) rolls without slipping on a plane turning at a
// constant rate Omega about z. With F the horizontal contact force on the ball,
//   m v' = F,   I w' = (-R z) x F,   v + w x (-R z) = Omega z x r   (rolling on the table),
// and the derivative of the rolling condition gives v' (1 + m R^2 / I) = Omega z x v:
//   v' = (2/7) Omega z x v.
// The centre circles at (2/7) Omega about a point fixed in the world, whatever the table's
// position. Set down co-moving with the table at r0 (v0 = Omega z x r0, w0 = Omega z), the circle
// has radius 3.5 |r0| about -2.5 r0, and the ball's spin about z stays Omega (the contact force is
// horizontal: no torque about z, the spin spring unloaded). Gravity is off (the contact is
// bilateral): no normal load, so no normal transient; the table is 1e4 times heavier than the
// ball's whole reach (its rate changes by < 1e-8).
//
// The path over one period of the circle (7 pi / Omega) follows the closed form; a drift of the
// anchors on the turning surface (the contact point carried with the wrong surface velocity)
// would shear the spring and move the ball off the circle (the first-order scheme drifted
// outward by about 1.7 Omega h per revolution).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

constexpr double kOmega = 2.0, kRadius = 0.02, kStart = 0.05;

using test::Num;

std::string SceneXml(double h) {
  return "<mujoco model=\"turntable\"><option timestep=\"" + Num(h) +
         "\" integrator=\"Euler\" gravity=\"0 0 0\"/><worldbody>"
         "<body name=\"table\"><joint name=\"spin\" type=\"hinge\" axis=\"0 0 1\"/>"
         "<geom name=\"table\" type=\"box\" size=\"0.5 0.5 0.01\" pos=\"0 0 -0.01\" mass=\"1e4\" contype=\"0\" "
         "conaffinity=\"0\"/></body>"
         "<body name=\"ball\" pos=\"" + Num(kStart) + " 0 " + Num(kRadius) + "\"><freejoint/>"
         "<geom name=\"ball\" type=\"sphere\" size=\"" + Num(kRadius) +
         "\" mass=\"0.03\" contype=\"0\" conaffinity=\"0\"/></body></worldbody>"
         "<extension><plugin plugin=\"biomorph.contact\"><instance name=\"ball_table\">"
         "<config key=\"geom1\" value=\"table\"/><config key=\"geom2\" value=\"ball\"/>"
         "<config key=\"surface1\" value=\"plane\"/><config key=\"params1\" value=\"inf,inf\"/>"
         "<config key=\"pos1\" value=\"0,0,0.01\"/>"
         "<config key=\"stiffness\" value=\"1e4,0.05\"/><config key=\"damping\" value=\"2,1e-4\"/>"
         "</instance></plugin></extension></mujoco>";
}

struct Path {
  double radius_error = 0.0;  // largest | |r - c| - 3.5 r0 | / (3.5 r0)
  double phase_error = 0.0;   // largest |angle of r - c - (2/7) Omega t| (rad)
  double spin_error = 0.0;    // largest |w_z - Omega| / Omega
  bool finite = true;
};

Path RollOnePeriod(double h) {
  const std::string path = test::WriteModel("turntable_" + Num(h) + ".xml", SceneXml(h));
  ModelPtr model = LoadModel(path);
  DataPtr data = MakeData(model.get());
  mjModel* m = model.get();
  mjData* d = data.get();
  // Co-moving with the table: qvel = (table rate; ball v in the world, w in the ball's axes).
  d->qvel[0] = kOmega;
  d->qvel[1 + 1] = kOmega * kStart;
  d->qvel[1 + 5] = kOmega;
  const double cx = -2.5 * kStart, circle = 3.5 * kStart;
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  const int steps = static_cast<int>(std::round(7.0 * M_PI / kOmega / h));
  Path p;
  double unwrapped = 0.0, previous = 0.0;  // angle of r - c, from its start (angle 0)
  for (int i = 0; i < steps && p.finite; ++i) {
    mj_step(m, d);
    const double x = d->qpos[1] - cx, y = d->qpos[2];
    const double angle = std::atan2(y, x);
    unwrapped += std::remainder(angle - previous, 2.0 * M_PI);
    previous = angle;
    p.finite = std::isfinite(x) && std::isfinite(y);
    p.radius_error = std::max(p.radius_error, std::abs(std::hypot(x, y) - circle) / circle);
    p.phase_error = std::max(p.phase_error, std::abs(unwrapped - 2.0 / 7.0 * kOmega * d->time));
    // The free joint's angular velocity is in the ball's axes: its world z component.
    const mjtNum* R = d->xmat + 9 * ball;
    const double w_z = R[6] * d->qvel[1 + 3] + R[7] * d->qvel[1 + 4] + R[8] * d->qvel[1 + 5];
    p.spin_error = std::max(p.spin_error, std::abs(w_z - kOmega) / kOmega);
  }
  return p;
}

TEST(Turntable, ABallCirclesAtTwoSeventhsOfTheTablesRateOnTheClosedFormCircle) {
  // h = 1 ms (the default hand's step), 0.5 ms, 0.25 ms.
  Path p[3];
  const double h[3] = {1e-3, 5e-4, 2.5e-4};
  for (int k = 0; k < 3; ++k) {
    p[k] = RollOnePeriod(h[k]);
    ASSERT_TRUE(p[k].finite) << h[k];
    std::printf("h = %g: radius error %.3g, phase error %.3g rad, spin error %.3g\n", h[k], p[k].radius_error,
                p[k].phase_error, p[k].spin_error);
    // Measured at 1 ms: 7.6e-4, 1.5e-3 rad, 7.2e-4; each falls about 10x per halving of h.
    EXPECT_LT(p[k].radius_error, 1.5e-3) << h[k];
    EXPECT_LT(p[k].phase_error, 3e-3) << h[k];
    EXPECT_LT(p[k].spin_error, 1.5e-3) << h[k];
  }
  // At least second order in h: a quarter of the step, at most 1/16 of the error.
  EXPECT_LT(p[2].radius_error, p[0].radius_error / 16.0);
  EXPECT_LT(p[2].phase_error, p[0].phase_error / 16.0);
}

}  // namespace
}  // namespace biomorph
