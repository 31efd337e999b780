// The pipelined loop (controller setting delay=period): the command of the state at t applies at
// t + 1/rate; the background worker, in either loop, changes where the update runs, not what it
// computes.
#include <cmath>
#include <cstring>
#include <vector>

#include "tests/control/hand_scenario.h"

namespace biomorph {
namespace {

// The default hand with its controller under `settings`, at its initial state.
struct ControlledHand {
  explicit ControlledHand(const std::function<void(ControllerSettings&)>& tweak)
      : model(LoadModel(HandModelPath())), m(model.get()), settings(ReadControllerSettings(m, HandModelPath())) {
    tweak(settings);
    controller = std::make_unique<HandController>(m, settings);
    data = MakeData(m);
    d = data.get();
    mj_forward(m, d);
    controller->Reset(d);
  }
  void Step() { controller->Step(m, d); }
  ModelPtr model;
  const mjModel* m;
  ControllerSettings settings;
  std::unique_ptr<HandController> controller;
  DataPtr data;
  mjData* d = nullptr;
};

// The default hand under `delay` with and without the worker, stepped side by side for 0.4 s (200
// updates): every step's ctrl and qpos bitwise the same, and the same number of updates.
void ExpectTheWorkerChangesNothing(CommandDelay delay) {
  ControlledHand threaded([delay](ControllerSettings& s) {
    s.delay = delay;
    s.worker = true;
  });
  ControlledHand inline_([delay](ControllerSettings& s) {
    s.delay = delay;
    s.worker = false;
  });
  const mjModel* m = threaded.m;
  const int steps = static_cast<int>(std::lround(0.4 / m->opt.timestep));
  int differing = 0;
  for (int i = 0; i < steps; ++i) {
    threaded.Step();
    inline_.Step();
    if (std::memcmp(threaded.d->ctrl, inline_.d->ctrl, sizeof(mjtNum) * m->nu) != 0 ||
        std::memcmp(threaded.d->qpos, inline_.d->qpos, sizeof(mjtNum) * m->nq) != 0) {
      ++differing;
    }
  }
  EXPECT_EQ(differing, 0) << "steps whose ctrl or qpos differ bitwise";
  EXPECT_EQ(threaded.controller->report().updates, inline_.controller->report().updates);
  EXPECT_GT(threaded.controller->report().updates, 150);
}

TEST(CommandDelay, TheWorkerThreadGivesTheSameCommandsAsTheCallingThread) {
  // delay = period: the worker distributes one update while the calling thread steps the physics
  // and computes the next one's reference (CommandPipeline).
  ExpectTheWorkerChangesNothing(CommandDelay::kPeriod);
}

TEST(CommandDelay, TheInstantaneousLoopGivesTheSameCommandsWithAndWithoutTheWorker) {
  // delay = none: the worker finishes the reference and prepares the physics step's implicit
  // system while the calling thread factors the force distribution (OverlappedUpdate); without it
  // the reference runs on the calling thread and mj_step2 prepares the system.
  ExpectTheWorkerChangesNothing(CommandDelay::kNone);
}

TEST(CommandDelay, EachCommandAppliesOnePeriodAfterItsState) {
  ControlledHand hand([](ControllerSettings& s) {
    s.delay = CommandDelay::kPeriod;
    s.worker = true;
  });
  const mjModel* m = hand.m;
  mjData* d = hand.d;
  const double period = 1.0 / hand.settings.rate;
  EXPECT_DOUBLE_EQ(hand.controller->latency(), period);
  // An independent controller computes, on a copy of the state at the first update (t = 0), the
  // command that the pipelined one must apply at its second update (t = period).
  HandController reference(m, hand.settings);
  mjData* d0 = mj_copyData(nullptr, m, d);
  reference.Reset(d0);
  reference.UpdateNow(m, d0);
  ASSERT_TRUE(reference.report().ok) << reference.report().message;
  const std::vector<mjtNum> initial(d->ctrl, d->ctrl + m->nu);
  const int per_period = static_cast<int>(std::lround(period / m->opt.timestep));
  for (int i = 0; i < per_period; ++i) {
    hand.Step();
    // Nothing is applied before t = period (the first update's command is still pending).
    for (int a = 0; a < m->nu; ++a) ASSERT_EQ(d->ctrl[a], initial[a]) << "step " << i << " actuator " << a;
  }
  hand.Step();  // the step at t = period runs the second update
  EXPECT_EQ(hand.controller->report().updates, 1);  // the report of the command now applied
  EXPECT_NEAR(hand.controller->report().time, 0.0, 1e-12);
  double worst = 0.0, scale = 0.0;
  for (int a = 0; a < m->nu; ++a) {
    worst = std::max(worst, std::abs(d->ctrl[a] - d0->ctrl[a]));
    scale = std::max(scale, std::abs(d0->ctrl[a]));
  }
  EXPECT_LE(worst, 1e-12 * std::max(scale, 1e-3)) << "largest motor command difference (m)";
  mj_deleteData(d0);
}

TEST(CommandDelay, ResetDropsThePendingUpdate) {
  ControlledHand hand([](ControllerSettings& s) { s.delay = CommandDelay::kPeriod; });
  const mjModel* m = hand.m;
  const int period = static_cast<int>(std::lround(1e-3 / m->opt.timestep));  // steps per 1 kHz update
  for (int i = 0; i < period + 1; ++i) hand.Step();  // updates at steps 0 and period: one applied, one pending
  EXPECT_EQ(hand.controller->report().updates, 1);
  mj_resetData(m, hand.d);
  mj_forward(m, hand.d);
  hand.controller->Reset(hand.d);
  EXPECT_EQ(hand.controller->report().updates, 0);
  const std::vector<mjtNum> initial(hand.d->ctrl, hand.d->ctrl + m->nu);
  for (int i = 0; i < period; ++i) hand.Step();  // the update at t = 0 after the reset: pending
  for (int a = 0; a < m->nu; ++a) EXPECT_EQ(hand.d->ctrl[a], initial[a]) << "actuator " << a;
}

}  // namespace
}  // namespace biomorph
