#include "controller/mujoco/command_pipeline.h"

namespace biomorph {

CommandPipeline::CommandPipeline(ControlUpdate* update, const mjModel* m, bool threaded) : update_(update) {
  inputs_.Resize(m, update->plant());
  command_.motor.resize(update->plant().num_tendons());
  if (threaded) worker_ = std::make_unique<BackgroundWorker>([this] { update_->Compute(inputs_, &command_); });
}

CommandPipeline::~CommandPipeline() { worker_.reset(); }  // waits for a running update, joins

void CommandPipeline::Submit(const mjModel* m, const mjData* d) {
  inputs_.Capture(m, d, update_->plant());
  pending_ = true;
  if (worker_) {
    worker_->Start();
  } else {
    update_->Compute(inputs_, &command_);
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
}

}  // namespace biomorph
