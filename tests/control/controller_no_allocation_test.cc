// The closed loop allocates nothing once running: the default hand stepped with its controller
// (the pipelined loop with its background worker, and the instantaneous loop), every malloc /
// calloc / realloc of the process counted by interposing them in this executable (glibc; the
// worker thread's too). Skipped under AddressSanitizer, which owns malloc.
#include <cmath>

#include "tests/control/hand_scenario.h"
#include "tests/malloc_counter.h"

namespace biomorph {
namespace {

#ifndef BIOMORPH_NO_MALLOC_HOOK
// Allocations while stepping the hand for `periods` control periods of 1 ms (after `warmup` steps).
long AllocationsWhileStepping(CommandDelay delay, int warmup, int periods, int* updates) {
  ModelPtr model = LoadModel(HandModelPath());
  const mjModel* m = model.get();
  ControllerSettings settings = ReadControllerSettings(m, HandModelPath());
  settings.delay = delay;
  HandController controller(m, settings);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);
  controller.Reset(d);
  for (int i = 0; i < warmup; ++i) controller.Step(m, d);
  const int before = controller.report().updates;
  g_allocations = 0;
  g_counting = true;
  const long steps = periods * std::lround(1e-3 / m->opt.timestep);  // the model's steps per update
  for (long i = 0; i < steps; ++i) controller.Step(m, d);
  g_counting = false;
  *updates = controller.report().updates - before;
  return g_allocations.load();
}
#endif

TEST(ControllerNoAllocation, TheClosedLoopDoesNotAllocate) {
#ifdef BIOMORPH_NO_MALLOC_HOOK
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  for (const CommandDelay delay : {CommandDelay::kPeriod, CommandDelay::kNone}) {
    SCOPED_TRACE(delay == CommandDelay::kPeriod ? "delay=period (background worker)" : "delay=none");
    int updates = 0;
    EXPECT_EQ(AllocationsWhileStepping(delay, 10, 100, &updates), 0);
    EXPECT_EQ(updates, 100);
  }
#endif
}

TEST(ControllerNoAllocation, TheCounterSeesAllocations) {
#ifdef BIOMORPH_NO_MALLOC_HOOK
  GTEST_SKIP() << "malloc is owned by the sanitizer";
#else
  g_allocations = 0;
  g_counting = true;
  void* volatile p = malloc(64);
  g_counting = false;
  free(p);
  EXPECT_EQ(g_allocations.load(), 1);
#endif
}

}  // namespace
}  // namespace biomorph
