// Who evaluates an mjData's biomorph contacts during mj_passive. By default each instance
// evaluates itself when MuJoCo calls it. With a runner set (SetContactEvaluationRunner), the
// model's first contact instance evaluates every contact instance as a batch of two halves, which
// the runner may run at once on two threads; each instance then applies its own wrench when MuJoCo
// calls it, in MuJoCo's order, so d->qfrc_passive and every output are bitwise the same either way.
// An evaluation reads d and writes only its own instance's state, outputs and linearization.
#pragma once

#include <mujoco/mujoco.h>

namespace biomorph {

class EvaluationRunner {
 public:
  using Part = void (*)(void* context, int half);
  // Runs part(context, 0) and part(context, 1), in either order or at once, and returns when both
  // have run. No allocation, no exception.
  virtual void RunHalves(Part part, void* context) = 0;

 protected:
  ~EvaluationRunner() = default;
};

// Sets the runner of d's contact evaluations (null: each instance alone, the default). Not owned:
// clear it before the runner goes. Does nothing for a model without biomorph contacts. No
// allocation, no exception.
void SetContactEvaluationRunner(const mjModel* m, mjData* d, EvaluationRunner* runner);

}  // namespace biomorph
