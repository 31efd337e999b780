// HandController attaches itself to the state it runs on (no Reset to forget) and stops, instead of
// starting over, when MuJoCo resets a diverged state.
#include <cmath>

#include <gtest/gtest.h>

#include "tests/control/hand_scenario.h"

namespace biomorph {
namespace {

struct Hand {
  explicit Hand(const std::string& path)
      : model(LoadModel(path)), m(model.get()), controller(m, ReadControllerSettings(m, path), path), data(MakeData(m)),
        d(data.get()) {}
  int object_qpos() const { return m->jnt_qposadr[m->body_jntadr[controller.update().object_body()]]; }
  Vec3 ReferencePosition() const { return controller.report().reference.X_WO.translation(); }
  Vec3 ObjectPosition() const { return Vec3(d->qpos[object_qpos()], d->qpos[object_qpos() + 1], d->qpos[object_qpos() + 2]); }
  ModelPtr model;
  const mjModel* m;
  HandController controller;
  DataPtr data;
  mjData* d;
};

TEST(ControllerAttachment, TheFirstStepStartsTheReferenceAtTheObjectPoseWithoutAnExplicitReset) {
  Hand hand(HandModelPath());
  // Move the object 2 mm before the controller ever sees the data: the reference must start there.
  hand.d->qpos[hand.object_qpos() + 2] += 2e-3;
  mj_forward(hand.m, hand.d);
  const Vec3 start = hand.ObjectPosition();
  ASSERT_TRUE(hand.controller.Step(hand.m, hand.d));
  EXPECT_LT((hand.ReferencePosition() - start).norm(), 1e-12) << "reference " << hand.ReferencePosition().transpose()
                                                               << " object at start " << start.transpose();
}

TEST(ControllerAttachment, TimeGoingBackReattachesTheControllerToTheNewState) {
  Hand hand(HandModelPath());
  mj_forward(hand.m, hand.d);
  for (int i = 0; i < 20; ++i) ASSERT_TRUE(hand.controller.Step(hand.m, hand.d));
  mj_resetData(hand.m, hand.d);
  hand.d->qpos[hand.object_qpos()] += 1e-3;  // a new start, 1 mm along x
  mj_forward(hand.m, hand.d);
  const Vec3 start = hand.ObjectPosition();
  ASSERT_TRUE(hand.controller.Step(hand.m, hand.d));
  EXPECT_LT((hand.ReferencePosition() - start).norm(), 1e-12);
}

TEST(ControllerAttachment, ADivergedStepReturnsFalseAndTheRunDoesNotStartOver) {
  // dt = 0.01 s with explicit springs (integration=explicit on one instance governs the model):
  // they diverge within a few steps.
  const std::string path = EditedHandModel("diverging", [](std::string xml) {
    int replaced = 0;
    xml = ReplaceAll(xml, "timestep=\"0.002\"", "timestep=\"0.01\"", &replaced);
    EXPECT_EQ(replaced, 1);
    xml = ReplaceAll(xml, "<instance name=\"f1_tip\">",
                     "<instance name=\"f1_tip\"><config key=\"integration\" value=\"explicit\"/>", &replaced);
    EXPECT_EQ(replaced, 1);
    return ReplaceAll(xml, "rate=500", "rate=100");
  });
  const RemoveOnExit cleanup{path};
  Hand hand(path);
  mj_forward(hand.m, hand.d);
  int steps = 0;
  while (steps < 10000 && hand.controller.Step(hand.m, hand.d)) ++steps;
  ASSERT_LT(steps, 10000) << "the run did not diverge";
  EXPECT_TRUE(hand.controller.diverged());
  const double time = hand.d->time;  // MuJoCo's reset state
  const mjtNum ctrl0 = hand.d->ctrl[0];
  for (int i = 0; i < 5; ++i) EXPECT_FALSE(hand.controller.Step(hand.m, hand.d));
  EXPECT_EQ(hand.d->time, time) << "a diverged controller steps no more";
  EXPECT_EQ(hand.d->ctrl[0], ctrl0);
  hand.controller.Reset(hand.d);
  EXPECT_FALSE(hand.controller.diverged());
}

}  // namespace
}  // namespace biomorph
