// backward_euler's constant h^2 J^T K rate takes each element's own deflection rate at the step's
// start (plugin/README.md "Integration"), not J v_n: a contact's deflection along the bodies' motion
// and Montana's rates (the anchors roll and slide), a tendon's stretch L' minus its motor's move
// over the step.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"
#include "tests/plugin/mjcf_number.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::Num;

// A 20 g bead on a vertical slide hangs from the world by a spatial tendon (k_t = 1e4 N/m, no
// damping: omega h = 0.71 at h = 1 ms) whose motor pays it out at u = 1 cm/s. The motor is moved
// the way the hand's controller moves it: between mj_step1 (the springs' evaluation, with the
// command of the last update) and mj_step2.
std::string PaidOutBead(const std::string& integration) {
  return test::WriteModel(
      "paid_out_bead_" + integration + ".xml",
      "<mujoco model=\"paid_out_bead\"><option timestep=\"0.001\" integrator=\"Euler\"/><worldbody>"
      "<site name=\"hook\" pos=\"0 0 0.3\"/><body name=\"bead\" pos=\"0 0 0.2\"><joint name=\"z\" type=\"slide\" "
      "axis=\"0 0 1\"/><geom type=\"sphere\" size=\"0.01\" mass=\"0.02\" contype=\"0\" conaffinity=\"0\"/>"
      "<site name=\"eye\" pos=\"0 0 0.01\"/></body></worldbody>"
      "<tendon><spatial name=\"string\"><site site=\"hook\"/><site site=\"eye\"/></spatial></tendon>"
      "<actuator><general name=\"string_motor\" tendon=\"string\" gainprm=\"0\"/></actuator>"
      "<extension><plugin plugin=\"biomorph.tendon\"><instance name=\"string\">"
      "<config key=\"stiffness\" value=\"1e4\"/><config key=\"motor\" value=\"string_motor\"/>"
      "<config key=\"integration\" value=\"" + integration + "\"/></instance></plugin></extension></mujoco>");
}

// The stretch's largest distance from its static value m g / k over the last half of a 1 s payout.
// between_phases: the motor is moved between mj_step1 and mj_step2 (the controller's way), else
// before mj_step (the command for the step's start).
double PayoutLag(const std::string& integration, double u, bool between_phases = true) {
  ModelPtr model = LoadModel(PaidOutBead(integration));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  const double h = m->opt.timestep, weight = 0.02 * 9.81, k = 1e4;
  // Start in the steady payout: the stretch m g / k, the bead descending at u, the motor at 0.
  mj_forward(m, d);
  d->qpos[0] -= weight / k - plant.tendon(d, 0).stretch();
  d->qvel[0] = -u;
  double worst = 0.0;
  for (int i = 0; i < 1000; ++i) {
    if (!between_phases) d->ctrl[0] = u * d->time;
    mj_step1(m, d);
    if (i >= 500) worst = std::max(worst, std::abs(plant.tendon(d, 0).stretch() - weight / k));
    if (between_phases) d->ctrl[0] = u * (d->time + h);  // the command for the step's end, as the controller writes it
    mj_step2(m, d);
  }
  return worst;
}

TEST(BackwardEulerRate, AMotorMovedBetweenTheStepsPhasesIsFollowedWithoutLag) {
  const double u = 0.01, h = 1e-3;
  const double backward = PayoutLag("backward_euler", u), implicit = PayoutLag("implicit", u);
  std::printf("stretch off m g / k while paying out at %g m/s: backward_euler %.3g m, implicit %.3g m (h u = %g m)\n",
              u, backward, implicit, h * u);
  // With the motor held at the step's start the stretch's rate is taken as L' = u and backward
  // Euler lags by h u = 1e-5 m.
  EXPECT_LT(backward, 0.01 * h * u);
  EXPECT_LT(implicit, 0.01 * h * u);
  // A motor moved before mj_step is seen by the evaluation of the step it drives, never as a move
  // over a step: backward Euler lags h u there, the velocity form does not.
  const double backward_before = PayoutLag("backward_euler", u, false), implicit_before = PayoutLag("implicit", u, false);
  std::printf("moved before mj_step: backward_euler %.3g m, implicit %.3g m\n", backward_before, implicit_before);
  EXPECT_NEAR(backward_before, h * u, 0.01 * h * u);
  EXPECT_LT(implicit_before, 0.01 * h * u);
}

// The sliding ball of tests/plugin/contact_options_test.cc (pushed at its top, spun backwards) under
// backward_euler: the reported deflection rate is the deflection's change along the trajectory,
// where J v_n (the ball's velocity normal to the floor at the application point, which the anchors
// leave behind the point under the ball as it spins) is not.
TEST(BackwardEulerRate, TheContactsDeflectionRateIsItsChangeAlongTheTrajectory) {
  const std::string xml = test::Substitute(
      test::ReadFile(test::TestModelPath("bouncing_ball.xml")), "@SLIP@",
      "<config key=\"slip\" value=\"true\"/><config key=\"friction\" value=\"0.2\"/>"
      "<config key=\"integration\" value=\"backward_euler\"/>");
  ModelPtr model = LoadModel(test::WriteModel("bouncing_ball_rate.xml", xml));
  const mjModel* m = model.get();
  const Plant p(m);
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  const double h = m->opt.timestep;
  for (int i = 0; i < 2000; ++i) mj_step(m, d);
  Vec6 previous = p.contact(d, 0).deflection();
  double worst_rate = 0.0, worst_jv = 0.0, largest_rate = 0.0;
  int slipping = 0;
  for (int i = 0; i < 3000; ++i) {
    d->xfrc_applied[6 * ball + 0] = 0.2;
    d->xfrc_applied[6 * ball + 4] = -0.004;
    mj_step(m, d);
    const ContactView c = p.contact(d, 0);
    ASSERT_TRUE(c.deflection_rate_set());
    slipping += c.slipping() ? 1 : 0;
    // The deflection's normal row along the step that led here: q_n - q_{n-1} = h v_n (semi-implicit
    // Euler), the anchors advanced along it, so its backward difference is the rate at v_n to O(h).
    const double change = (c.deflection()(2) - previous(2)) / h;
    previous = c.deflection();
    // J v_n's normal row: the ball's velocity at the application point along the floor's normal
    // (world z; the floor is still).
    const Vec3 omega = Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>>(d->xmat + 9 * ball) *
                       Vec3(d->qvel[3], d->qvel[4], d->qvel[5]);
    const Vec3 v = Vec3(d->qvel[0], d->qvel[1], d->qvel[2]) + omega.cross(c.origin() - Vec3(d->xpos[3 * ball], d->xpos[3 * ball + 1], d->xpos[3 * ball + 2]));
    if (i < 100) continue;  // past the push's first transient
    worst_rate = std::max(worst_rate, std::abs(c.deflection_rate()(2) - change));
    worst_jv = std::max(worst_jv, std::abs(v(2) - change));
    largest_rate = std::max(largest_rate, std::abs(c.deflection_rate()(2)));
  }
  std::printf("slipping %d steps; normal row: |rate - change| <= %.3g m/s, |J v - change| <= %.3g m/s, |rate| <= %.3g m/s\n",
              slipping, worst_rate, worst_jv, largest_rate);
  EXPECT_GT(slipping, 2000);
  EXPECT_GT(worst_jv, 1e-3);
  EXPECT_LT(worst_rate, 1e-2 * worst_jv);
}

// The motors' displacements are latched with the system: a copy made between mj_step1 and mj_step2
// (its own plugin data, evaluated elsewhere) whose motors are then moved like the original's
// finishes the step bitwise alike; and the move counts (a copy whose motors stay does not).
TEST(BackwardEulerRate, ACopyBetweenTheStepsPhasesTakesTheMotorsMoveAlike) {
  std::string xml = test::ReadFile(test::ModelPath("hand3.xml"));
  const std::string open = "<instance name=\"f1_tip\">";
  xml.insert(xml.find(open) + open.size(), "<config key=\"integration\" value=\"backward_euler\"/>");
  ModelPtr model = LoadModel(test::WriteModel("hand_backward_euler_copy.xml", xml));
  const mjModel* m = model.get();
  DataPtr d = MakeData(m), copy = MakeData(m), held = MakeData(m);
  for (int i = 0; i < 20; ++i) {
    mj_step1(m, d.get());
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 1e-3 * std::sin(0.3 * i + a);
    mj_step2(m, d.get());
  }
  mj_step1(m, d.get());
  mj_copyData(copy.get(), m, d.get());
  mj_copyData(held.get(), m, d.get());
  for (int a = 0; a < m->nu; ++a) d->ctrl[a] = copy->ctrl[a] = 1e-3 * std::sin(0.3 * 20 + a);
  mj_step2(m, d.get());
  mj_step2(m, copy.get());
  mj_step2(m, held.get());
  for (int i = 0; i < m->nq; ++i) EXPECT_EQ(copy->qpos[i], d->qpos[i]) << "qpos " << i;
  for (int i = 0; i < m->nv; ++i) EXPECT_EQ(copy->qvel[i], d->qvel[i]) << "qvel " << i;
  double changed = 0.0;
  for (int i = 0; i < m->nv; ++i) changed = std::max(changed, std::abs(held->qvel[i] - d->qvel[i]));
  EXPECT_GT(changed, 1e-9) << "largest velocity change by the motors' move (m/s, rad/s)";
}

}  // namespace
}  // namespace biomorph
