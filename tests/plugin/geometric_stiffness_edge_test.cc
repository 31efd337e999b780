// What the springs' linearization leaves explicit has its own stability edge (plugin/README.md,
// "Integration"): a tendon's tension through its turning path, t d^2L/dq^2.
//
// A 10 g bob on two slides (x, y) hangs between two world anchors at (-l, 0, 0) and (l, 0, 0) on two
// tendons, each of stiffness k, damping d and preload t (rest length auto: the bob's rest pose is
// at zero stretch, tension t). Two modes:
//   axial    x:  omega_a^2 = 2 k / m, c = 2 d / m  (the tendons' rows of ten_J: in the implicit system)
//   lateral  y:  omega_l^2 = 2 t / (m l)           (J = dL/dy = y / l vanishes at the rest pose: the
//               restoring force 2 t y / l is the tension turning with the path, not in K_q = J^T k J,
//               so it is integrated explicitly by MuJoCo's semi-implicit Euler in every mode)
// With k = 1e4 N/m, t = 10 N, l = 5 cm: h*_l = 2 / omega_l = 10 ms, seven times the axial edge
// (1.41 ms). Under `implicit` and `backward_euler` the bob is stable at 0.95 h*_l (the lateral
// deflection within the explicit scheme's invariant bound y0 / sqrt(1 - (omega_l h)^2 / 4)) and
// unstable at 1.05 h*_l: y_{n+1} / y_n tends to the scheme's root lambda = -(2.41 + sqrt(1.81)) / 2
// = -1.877 of y_{n+1} - (2 - (omega_l h)^2) y_n + y_{n-1} = 0. Beyond the linear range the growth
// stops: the tendons' rows turn toward y (J_y = y / l) and the implicit system's h^2 k J_y^2 slows
// the lateral mode below its edge (at y ~ l sqrt(0.1 m / (2 k h^2)) ~ 1 mm): a limit cycle (measured
// peaks 1.7 mm implicit, 2.3 mm backward Euler), not a divergence. Under `explicit` the bob diverges at 0.95 h*_l through its axial mode.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

constexpr double kMass = 0.01, kHalfSpan = 0.05, kTension = 10.0, kStiffness = 1e4, kDamping = 0.5;

using test::Num;

double LateralEdge() { return 2.0 / std::sqrt(2.0 * kTension / (kMass * kHalfSpan)); }

std::string Cord(const std::string& name, const std::string& integration) {
  return "<instance name=\"" + name + "\"><config key=\"stiffness\" value=\"" + Num(kStiffness) +
         "\"/><config key=\"damping\" value=\"" + Num(kDamping) + "\"/><config key=\"preload\" value=\"" +
         Num(kTension) + "\"/><config key=\"integration\" value=\"" + integration + "\"/></instance>";
}

std::string SceneXml(double h, const std::string& integration) {
  const std::string l = Num(kHalfSpan);
  return "<mujoco model=\"string_bob\"><option timestep=\"" + Num(h) +
         "\" integrator=\"Euler\" gravity=\"0 0 0\"/><worldbody>"
         "<site name=\"left\" pos=\"-" + l + " 0 0\"/><site name=\"right\" pos=\"" + l + " 0 0\"/>"
         "<body name=\"bob\"><joint name=\"x\" type=\"slide\" axis=\"1 0 0\"/>"
         "<joint name=\"y\" type=\"slide\" axis=\"0 1 0\"/>"
         "<geom type=\"sphere\" size=\"0.005\" mass=\"" + Num(kMass) + "\" contype=\"0\" conaffinity=\"0\"/>"
         "<site name=\"hook\"/></body></worldbody><tendon>"
         "<spatial name=\"west\"><site site=\"left\"/><site site=\"hook\"/></spatial>"
         "<spatial name=\"east\"><site site=\"right\"/><site site=\"hook\"/></spatial></tendon>"
         "<extension><plugin plugin=\"biomorph.tendon\">" + Cord("west", integration) + Cord("east", integration) +
         "</plugin></extension></mujoco>";
}

constexpr double kAxialStart = 1e-5, kLateralStart = 1e-8;

struct BobRun {
  double lateral_peak = 0.0, axial_peak = 0.0;
  std::vector<double> lateral;  // y after each step
  bool finite = true;
};

// From rest at x = 10 um, y = 10 nm, `steps` steps.
BobRun Simulate(double h, const std::string& integration, int steps) {
  const std::string path = test::WriteModel("geometric_edge_" + integration + ".xml", SceneXml(h, integration));
  ModelPtr model = LoadModel(path);
  DataPtr data = MakeData(model.get());
  mjModel* m = model.get();
  mjData* d = data.get();
  d->qpos[0] = kAxialStart;
  d->qpos[1] = kLateralStart;
  BobRun run;
  for (int i = 0; i < steps && run.finite; ++i) {
    mj_step(m, d);
    run.finite = std::isfinite(d->qpos[0]) && std::isfinite(d->qpos[1]) && std::abs(d->qpos[1]) < kHalfSpan &&
                 std::abs(d->qpos[0]) < kHalfSpan;
    run.axial_peak = std::max(run.axial_peak, std::abs(d->qpos[0]));
    run.lateral_peak = std::max(run.lateral_peak, std::abs(d->qpos[1]));
    run.lateral.push_back(d->qpos[1]);
  }
  return run;
}

class GeometricStiffnessEdge : public ::testing::TestWithParam<const char*> {};

TEST_P(GeometricStiffnessEdge, ATendonsLateralModeIsStableJustBelowItsExplicitEdgeAndGrowsByTheSchemesRootAbove) {
  const std::string integration = GetParam();
  const double edge = LateralEdge();
  const double a_below = std::pow(0.95 * 2.0, 2), a_above = std::pow(1.05 * 2.0, 2);  // (omega_l h)^2
  const BobRun below = Simulate(0.95 * edge, integration, 600);
  ASSERT_TRUE(below.finite) << integration << " at 0.95 h*_l = " << 0.95 * edge;
  // The explicit scheme's invariant bounds the lateral deflection; 1 % for the path's
  // nonlinearity and the implicit system's h^2 k J_y^2 (both of order (y / l)^2).
  EXPECT_LE(below.lateral_peak, kLateralStart / std::sqrt(1.0 - a_below / 4.0) * 1.01)
      << integration << ": " << below.lateral_peak;
  // The axial mode, seven times beyond its own explicit edge, stays within (I.2)'s invariant
  // bound (a factor 1.16 here; backward Euler: within its start).
  EXPECT_LE(below.axial_peak, 1.2 * kAxialStart) << integration;
  const BobRun above = Simulate(1.05 * edge, integration, 600);
  ASSERT_TRUE(above.finite) << integration;
  const double root = -(a_above - 2.0 + std::sqrt((a_above - 2.0) * (a_above - 2.0) - 4.0)) / 2.0;
  // Steps 8..12: the decaying root's share has fallen below 1e-5 of the growing one's, and y is
  // still below 0.1 mm (y / l < 0.2 %: linear).
  for (int n = 8; n < 12; ++n) {
    EXPECT_NEAR(above.lateral[n + 1] / above.lateral[n], root, 1e-3 * std::abs(root)) << integration << " step " << n;
  }
  EXPECT_LT(std::abs(above.lateral[12]), 1e-4) << integration;
  EXPECT_GT(above.lateral_peak, 1e4 * kLateralStart) << integration;
}

INSTANTIATE_TEST_SUITE_P(ImplicitForms, GeometricStiffnessEdge, ::testing::Values("implicit", "backward_euler"),
                         [](const auto& info) { return std::string(info.param); });

TEST(GeometricStiffnessEdge, ExplicitSpringsDivergeThereThroughTheAxialMode) {
  const BobRun run = Simulate(0.95 * LateralEdge(), "explicit", 600);
  EXPECT_TRUE(!run.finite || run.axial_peak > 1e3 * kAxialStart);
}

}  // namespace
}  // namespace biomorph
