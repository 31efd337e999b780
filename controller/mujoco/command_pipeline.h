// The pipelined control loop (settings.delay = period), as a class of its own: each update works
// on inputs captured at t while the physics steps on, and its command takes effect one period
// later, at t + 1/rate.
//
// An update runs in its two stages (ControlUpdate::Reference, then Distribute; control_update.h).
// Prepare captures the inputs into a free slot and runs the reference there on the calling thread
// (the object's reference, G and J_c' q'), beside the previous update's Distribute on the
// background worker (the reference accelerations and FB, the force distribution, the optimizer and
// the commands); Launch then starts this update's Distribute (on the worker when `threaded`, else
// at once on the calling thread: the same numbers); Collect waits for it and hands over its
// command. Two slots (inputs and reference result) let one update's reference overlap the last
// one's distribution: a period costs about the larger of (physics + reference) and Distribute, not
// their sum. Each stage of the update is touched by one thread at a time.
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

  // Captures d (after mj_step1 or mj_forward) and runs the update's reference on it, while a pending
  // update may still be distributing. Precondition: nothing prepared.
  void Prepare(const mjModel* m, const mjData* d);
  // Starts the prepared update's distribution. Precondition: prepared, nothing pending (Collect or
  // Drop first).
  void Launch();
  // Waits for the pending update and copies its command and report out; false when none is pending.
  bool Collect(ControlCommand* command, ControlReport* report);
  // Waits for a pending update and forgets it and any prepared one.
  void Drop();
  bool pending() const { return pending_; }

 private:
  struct Slot {
    ControlInputs inputs;
    ReferenceResult reference;
  };

  ControlUpdate* update_;
  Slot slots_[2];
  int prepared_ = -1;  // the slot Prepare filled, not yet launched
  int running_ = -1;   // the pending update's slot
  ControlCommand command_;
  bool pending_ = false;
  std::unique_ptr<BackgroundWorker> worker_;
};

}  // namespace biomorph
