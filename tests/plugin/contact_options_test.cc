// The per-contact options in a simulation: unilateral (the ball leaves the floor: no force,
// `separated`; it lands again and rests) and slip (pushed harder than friction allows, the ball
// slides with its tangential force on the cone boundary, `slipping`).
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {


// tests/plugin/models/bouncing_ball.xml with the given <config> elements in place of @SLIP@.
std::string BallModel(const std::string& slip) {
  return test::WriteModel("bouncing_ball_" + std::to_string(slip.size()) + ".xml",
                          test::Substitute(test::ReadFile(test::TestModelPath("bouncing_ball.xml")), "@SLIP@", slip));
}

TEST(ContactOptions, UnilateralContactSeparatesAndLandsAgain) {
  ModelPtr model = LoadModel(BallModel(""));
  const mjModel* m = model.get();
  const Plant p(m);
  DataPtr d = MakeData(m);
  for (int i = 0; i < 2000; ++i) mj_step(m, d.get());  // settle
  EXPECT_NEAR(p.contact(d.get(), 0).force()(2), 0.03 * 9.81, 1e-3);
  d->qvel[2] = 0.3;  // toss: up 4.6 mm, back after 61 ms
  d->qvel[4] = 20.0;  // and spin it about y while in the air
  int separated_steps = 0;
  double highest = 0.0;
  for (int i = 0; i < 3000; ++i) {
    mj_step(m, d.get());
    const ContactView c = p.contact(d.get(), 0);
    if (c.separated()) {
      ++separated_steps;
      EXPECT_EQ(c.force().norm(), 0.0);
      EXPECT_EQ(c.energy(), 0.0);
    }
    EXPECT_GE(c.force()(2), 0.0);  // never tensile
    highest = std::max(highest, d->qpos[2] - 0.02);
  }
  std::printf("separated for %d steps, highest %.4f m\n", separated_steps, highest);
  EXPECT_GT(separated_steps, 400);
  EXPECT_GT(highest, 0.003);
  // It landed again: compressed, at rest on the anchors re-seated under it (no snap back to
  // where it took off).
  for (int i = 0; i < 5000; ++i) mj_step(m, d.get());
  mj_forward(m, d.get());  // outputs at the present state (mj_step's are from its start)
  const ContactView c = p.contact(d.get(), 0);
  EXPECT_FALSE(c.separated());
  EXPECT_NEAR(c.force()(2), 0.03 * 9.81, 1e-3);
  EXPECT_LT(c.deflection().head<2>().norm(), 1e-6);
  EXPECT_NEAR(c.eta()(0), d->qpos[0], 1e-6);  // the floor's anchor under the ball
}

// Under both implicit forms: backward_euler's constant takes the deflection's own rate (the anchors
// roll and slide; J v_n, the bodies' relative velocity at the application point, put the normal
// force 0.14 N off the weight: plugin/README.md "Integration").
class SlipUnder : public ::testing::TestWithParam<std::string> {};

TEST_P(SlipUnder, SlipKeepsTheTangentialForceOnTheCone) {
  const double mu = 0.2, weight = 0.03 * 9.81;
  ModelPtr model = LoadModel(BallModel("<config key=\"slip\" value=\"true\"/><config key=\"friction\" value=\"0.2\"/>"
                                       "<config key=\"integration\" value=\"" + GetParam() + "\"/>"));
  const mjModel* m = model.get();
  const Plant p(m);
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  DataPtr d = MakeData(m);
  for (int i = 0; i < 2000; ++i) mj_step(m, d.get());
  // Push at the centre with twice what friction can hold when rolling is blocked? Rolling is
  // free, so a push at the centre mostly rolls the ball; push at the top instead, with a torque
  // that spins it backwards as well, so that the contact must slide.
  const double x0 = d->qpos[0];
  double angle = 0.0, previous = 2.0 * std::atan2(d->qpos[5], d->qpos[3]);
  int slipping_steps = 0;
  for (int i = 0; i < 3000; ++i) {
    d->xfrc_applied[6 * ball + 0] = 0.2;      // N along +x
    d->xfrc_applied[6 * ball + 4] = -0.004;   // N m about -y: against the rolling
    mj_step(m, d.get());
    const ContactView c = p.contact(d.get(), 0);
    if (c.slipping()) {
      ++slipping_steps;
      EXPECT_NEAR(c.force().head<2>().norm(), mu * c.force()(2), 1e-9);
    }
    EXPECT_LE(c.force().head<2>().norm(), mu * c.force()(2) + 1e-9);
    const double current = 2.0 * std::atan2(d->qpos[5], d->qpos[3]);
    angle += std::remainder(current - previous, 2.0 * M_PI);
    previous = current;
  }
  const double distance = d->qpos[0] - x0;
  std::printf("slipping %d steps, distance %.4f m, R * angle %.4f m\n", slipping_steps, distance,
              0.02 * angle);
  EXPECT_GT(slipping_steps, 2000);
  EXPECT_GT(distance - 0.02 * angle, 0.01);  // it slid, not rolled
  std::printf("%s: normal force %.4f N, weight %.4f N\n", GetParam().c_str(), p.contact(d.get(), 0).force()(2), weight);
  EXPECT_NEAR(p.contact(d.get(), 0).force()(2), weight, 0.02 * weight);
}

INSTANTIATE_TEST_SUITE_P(ContactOptions, SlipUnder, ::testing::Values("implicit", "backward_euler"));

}  // namespace
}  // namespace biomorph
