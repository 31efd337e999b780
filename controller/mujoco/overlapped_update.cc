#include "controller/mujoco/overlapped_update.h"

#include "plugin/mujoco/implicit_integration.h"

namespace biomorph {

OverlappedUpdate::OverlappedUpdate(ControlUpdate* update, const mjModel* m, bool threaded)
    : update_(update), reference_(update->MakeReferenceResult()) {
  inputs_.Resize(m, update->plant());
  if (threaded) {
    worker_ = std::make_unique<BackgroundWorker>([this] {
      update_->EndReference(inputs_, &reference_);
      PrepareImplicitStep(step_model_, step_data_);
    });
  }
}

OverlappedUpdate::~OverlappedUpdate() { worker_.reset(); }  // joins the worker before the members go

void OverlappedUpdate::Run(const mjModel* m, mjData* d, ControlCommand* command) {
  inputs_.Capture(m, d, update_->plant());
  update_->BeginReference(inputs_, &reference_);
  if (worker_) {
    step_model_ = m;
    step_data_ = d;
    worker_->Start();
    update_->Factor(inputs_, reference_);
    // A worker that has not begun yet (asleep after a long pause between updates, or its core
    // taken) is not waited for: the calling thread runs the reference itself and leaves the
    // implicit step to mj_step2.
    if (worker_->Withdraw()) {
      update_->EndReference(inputs_, &reference_);
    } else {
      worker_->Wait();
    }
  } else {
    update_->EndReference(inputs_, &reference_);
    update_->Factor(inputs_, reference_);
  }
  update_->Finish(inputs_, reference_, command);
}

}  // namespace biomorph
