// The pipelined control loop (settings.delay = period), as a class of its own: each update works
// on inputs captured at t while the physics steps on, and its command takes effect one period
// later, at t + 1/rate. Submit copies the inputs into the pipeline's own buffer and starts the
// update (on the background worker when `threaded`, else at once on the calling thread: the same
// numbers); Collect waits for it and hands over its command. The update itself (ControlUpdate) is
// only touched by one thread at a time: the worker between Submit and Collect, the caller
// otherwise.
#pragma once

#include <memory>

#include "controller/mujoco/background_worker.h"
#include "controller/mujoco/control_inputs.h"
#include "controller/mujoco/control_update.h"

namespace biomorph {

class CommandPipeline {
 public:
  CommandPipeline(ControlUpdate* update, const mjModel* m, bool threaded);
  ~CommandPipeline();
  CommandPipeline(const CommandPipeline&) = delete;
  CommandPipeline& operator=(const CommandPipeline&) = delete;

  // Captures d (after mj_step1 or mj_forward) and starts an update on it. Precondition: nothing
  // pending (Collect or Drop first).
  void Submit(const mjModel* m, const mjData* d);
  // Waits for the pending update and copies its command and report out; false when none is pending.
  bool Collect(ControlCommand* command, ControlReport* report);
  // Waits for a pending update and forgets it.
  void Drop();
  bool pending() const { return pending_; }

 private:
  ControlUpdate* update_;
  ControlInputs inputs_;
  ControlCommand command_;
  bool pending_ = false;
  std::unique_ptr<BackgroundWorker> worker_;
};

}  // namespace biomorph
