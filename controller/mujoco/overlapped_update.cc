#include "controller/mujoco/overlapped_update.h"

#include "plugin/mujoco/implicit_integration.h"

namespace biomorph {

OverlappedUpdate::OverlappedUpdate(ControlUpdate* update, const mjModel* m, bool threaded)
    : update_(update), reference_(update->MakeReferenceResult()) {
  inputs_.Resize(m, update->plant(), update->columns());
  if (threaded) worker_ = std::make_unique<BackgroundWorker>([this] { Job(); });
}

OverlappedUpdate::~OverlappedUpdate() { worker_.reset(); }  // joins the worker before the members go

void OverlappedUpdate::Run(const mjModel* m, mjData* d, ControlCommand* command) {
  inputs_.Capture(m, d, update_->plant());
  update_->BeginReference(inputs_, &reference_);
  if (worker_) {
    step_data_ = d;
    help_job_ = false;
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

void OverlappedUpdate::Job() {
  if (help_job_) {
    Help();  // returns at once when mj_step1 is already over
    return;
  }
  update_->EndReference(inputs_, &reference_);
  if (ImplicitIntegrator* integrator = update_->plant().implicit_integrator(step_data_)) integrator->Prepare();
}

void OverlappedUpdate::Step1(const mjModel* m, mjData* d) {
  if (!worker_) {
    mj_step1(m, d);
    return;
  }
  help_job_ = true;
  helping_.store(true, std::memory_order_relaxed);
  worker_->Start();  // publishes help_job_ and helping_
  // The runner is cleared and the worker released however mj_step1 ends (MuJoCo's error handler
  // may throw, as the Python bindings' does).
  struct Release {
    OverlappedUpdate* self;
    mjData* d;
    ~Release() {
      self->update_->plant().SetContactEvaluationRunner(d, nullptr);
      self->helping_.store(false, std::memory_order_release);
      if (!self->worker_->Withdraw()) self->worker_->Wait();
    }
  } release{this, d};
  update_->plant().SetContactEvaluationRunner(d, this);
  mj_step1(m, d);
}

void OverlappedUpdate::RunHalves(Part part, void* context) {
  part_ = part;
  context_ = context;
  const unsigned n = posted_.load(std::memory_order_relaxed) + 1;
  posted_.store(n, std::memory_order_release);  // publishes part_ and context_
  part(context, 0);
  unsigned open = n - 1;
  if (claimed_.compare_exchange_strong(open, n, std::memory_order_acq_rel)) {
    part(context, 1);  // the worker has not taken it
    return;
  }
  while (done_.load(std::memory_order_acquire) != n) internal::Pause();  // the worker is running it
}

void OverlappedUpdate::Help() {
  while (helping_.load(std::memory_order_acquire)) {
    const unsigned n = posted_.load(std::memory_order_acquire);
    unsigned open = n - 1;
    if (n != claimed_.load(std::memory_order_relaxed) &&
        claimed_.compare_exchange_strong(open, n, std::memory_order_acq_rel)) {
      part_(context_, 1);
      done_.store(n, std::memory_order_release);
    } else {
      internal::Pause();
    }
  }
}

}  // namespace biomorph
