#include "controller/mujoco/command_pipeline.h"

namespace biomorph {

CommandPipeline::CommandPipeline(ControlUpdate* update, const mjModel* m, bool threaded) : update_(update) {
  for (Slot& slot : slots_) {
    slot.inputs.Resize(m, update->plant(), update->columns());
    slot.reference = update->MakeReferenceResult();
  }
  command_.motor.resize(update->plant().num_tendons());
  if (threaded) {
    worker_ = std::make_unique<BackgroundWorker>([this] {
      Slot& slot = slots_[running_];
      update_->Distribute(slot.inputs, &slot.reference, &command_);
    });
  }
}

CommandPipeline::~CommandPipeline() { worker_.reset(); }  // waits for a running update, joins

void CommandPipeline::Prepare(const mjModel* m, const mjData* d) {
  const int slot = running_ == 0 ? 1 : 0;  // not the pending update's
  Slot& s = slots_[slot];
  s.inputs.Capture(m, d, update_->plant());
  update_->Reference(s.inputs, &s.reference);
  prepared_ = slot;
}

void CommandPipeline::Launch() {
  running_ = prepared_;
  prepared_ = -1;
  pending_ = true;
  if (worker_) {
    worker_->Start();
  } else {
    Slot& slot = slots_[running_];
    update_->Distribute(slot.inputs, &slot.reference, &command_);
  }
}

bool CommandPipeline::Collect(ControlCommand* command, ControlReport* report) {
  if (!pending_) return false;
  if (worker_) worker_->Wait();
  pending_ = false;
  command->motor = command_.motor;
  *report = update_->report();  // copy-assignment keeps the target's reserved message capacity
  return true;
}

void CommandPipeline::Drop() {
  if (worker_) worker_->Wait();
  pending_ = false;
  prepared_ = -1;
}

}  // namespace biomorph
