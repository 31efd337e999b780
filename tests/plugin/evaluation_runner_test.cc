// A runner of the contacts' evaluations (SetContactEvaluationRunner, plugin/mujoco/
// evaluation_runner.h): the model's first contact instance evaluates every contact as a batch of
// two halves, which the runner may run in either order or at once on two threads, and each instance
// applies its own wrench in MuJoCo's order. The simulation is bitwise the one without a runner.
#include <cmath>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/mujoco/evaluation_runner.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::ModelPath;

// Counts its batches; runs the halves in order, second-first, or the second on another thread.
class TestRunner : public EvaluationRunner {
 public:
  enum class Order { kInOrder, kReversed, kThreaded };
  explicit TestRunner(Order order) : order_(order) {}
  void RunHalves(Part part, void* context) override {
    ++batches;
    switch (order_) {
      case Order::kInOrder:
        part(context, 0);
        part(context, 1);
        break;
      case Order::kReversed:
        part(context, 1);
        part(context, 0);
        break;
      case Order::kThreaded: {
        std::thread other([&] { part(context, 1); });
        part(context, 0);
        other.join();
        break;
      }
    }
  }
  int batches = 0;

 private:
  Order order_;
};

struct RunnerCase {
  const char* sentence;
  TestRunner::Order order;
};
void PrintTo(const RunnerCase& c, std::ostream* os) { *os << c.sentence; }

class ContactEvaluationRunner : public ::testing::TestWithParam<RunnerCase> {};

void DriveTheMotors(const mjModel* m, mjData* d, int i) {
  for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 2e-3 * std::sin(0.2 * i + a);
}

TEST_P(ContactEvaluationRunner, TheHandStepsBitwiseAsWithoutARunnerAndClearingItRestoresTheDefault) {
  ModelPtr model = LoadModel(ModelPath("hand3.xml"));
  const mjModel* m = model.get();
  DataPtr batched = MakeData(m), plain = MakeData(m);
  TestRunner runner(GetParam().order);
  SetContactEvaluationRunner(m, batched.get(), &runner);
  const int steps = 40;
  for (int i = 0; i < steps; ++i) {
    if (i == steps / 2) SetContactEvaluationRunner(m, batched.get(), nullptr);
    for (mjData* d : {batched.get(), plain.get()}) {
      DriveTheMotors(m, d, i);
      mj_step(m, d);
    }
    for (int k = 0; k < m->nq; ++k) ASSERT_EQ(batched->qpos[k], plain->qpos[k]) << "step " << i << " qpos " << k;
    for (int k = 0; k < m->nv; ++k) {
      ASSERT_EQ(batched->qvel[k], plain->qvel[k]) << "step " << i << " qvel " << k;
      ASSERT_EQ(batched->qfrc_passive[k], plain->qfrc_passive[k]) << "step " << i << " qfrc_passive " << k;
    }
    for (int k = 0; k < m->npluginstate; ++k) {
      ASSERT_EQ(batched->plugin_state[k], plain->plugin_state[k]) << "step " << i << " plugin_state " << k;
    }
  }
  // One batch per evaluation (mj_step evaluates once) while the runner was set, none after.
  EXPECT_EQ(runner.batches, steps / 2);
}

INSTANTIATE_TEST_SUITE_P(Orders, ContactEvaluationRunner,
                         ::testing::Values(RunnerCase{"in order", TestRunner::Order::kInOrder},
                                           RunnerCase{"second half first", TestRunner::Order::kReversed},
                                           RunnerCase{"the second half on another thread", TestRunner::Order::kThreaded}),
                         [](const ::testing::TestParamInfo<RunnerCase>& info) {
                           switch (info.param.order) {
                             case TestRunner::Order::kInOrder: return std::string("InOrder");
                             case TestRunner::Order::kReversed: return std::string("Reversed");
                             case TestRunner::Order::kThreaded: return std::string("Threaded");
                           }
                           return std::string("Unknown");
                         });

}  // namespace
}  // namespace biomorph
