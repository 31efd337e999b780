#include "controller/mujoco/hand_controller.h"

#include <cmath>

#include "plugin/mujoco/config.h"

namespace biomorph {
HandController::HandController(const mjModel* m, const ControllerSettings& settings, const std::string& model_path) {
  if (m->opt.integrator == mjINT_RK4) {
    throw ConfigError(ConfigMessage(model_path, "option", "integrator", "RK4",
                                    "cannot run the controller: it steps with mj_step1 / mj_step2, which "
                                    "integrate RK4 as Euler; use integrator=\"Euler\""));
  }
  update_ = std::make_unique<ControlUpdate>(m, settings, model_path);
  inputs_.Resize(m, update_->plant(), update_->columns());
  command_.motor.resize(update_->plant().num_tendons());
  if (update_->latency() > 0.0) {
    pipeline_ = std::make_unique<CommandPipeline>(update_.get(), m, settings.worker);
  } else {
    overlapped_ = std::make_unique<OverlappedUpdate>(update_.get(), m, settings.worker);
  }
  published_.message.reserve(kReportMessageCapacity);
}

HandController::~HandController() {  // joins the worker before the update goes
  pipeline_.reset();
  overlapped_.reset();
}

void HandController::Reset(const mjData* d) {
  if (pipeline_) pipeline_->Drop();
  update_->Reset(Eigen::Map<const Eigen::VectorXd>(d->qpos, inputs_.qpos.size()));
  next_update_ = d->time;
  published_ = ControlReport{};
  published_.message.reserve(kReportMessageCapacity);
  published_.reference = update_->report().reference;  // the start pose until a command applies
  reset_ = true;
  diverged_ = false;
  last_time_ = d->time;
}

int DivergenceResets(const mjData* d) {
  return d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number + d->warning[mjWARN_BADQACC].number;
}

bool HandController::Step(const mjModel* m, mjData* d) {
  if (diverged_) return false;
  const int resets = DivergenceResets(d);
  if (overlapped_) {
    overlapped_->Step1(m, d);  // the worker, if any, evaluates half of the contacts
  } else {
    mj_step1(m, d);
  }
  if (DivergenceResets(d) == resets) Update(m, d);
  mj_step2(m, d);
  if (DivergenceResets(d) != resets) {
    // MuJoCo found a non-finite state and reset d to the model's initial state: the run failed. The
    // controller stops there instead of starting over from the reset state.
    diverged_ = true;
    return false;
  }
  return true;
}

bool StepHands(const mjModel* m, mjData* d, const std::vector<HandController*>& controllers) {
  for (const HandController* c : controllers) {
    if (c->diverged_) return false;
  }
  const int resets = DivergenceResets(d);
  mj_step1(m, d);
  if (DivergenceResets(d) == resets) {
    for (HandController* c : controllers) c->Update(m, d);
  }
  mj_step2(m, d);
  if (DivergenceResets(d) == resets) return true;
  for (HandController* c : controllers) c->diverged_ = true;
  return false;
}

void HandController::Apply(const ControlCommand& command, mjData* d) const {
  const ControlUpdate& u = *update_;
  for (int h = 0; h < command.motor.size(); ++h) {
    if (std::isfinite(command.motor(h))) d->ctrl[u.tendon(h).config.motor_ctrl] = command.motor(h);
  }
}

bool HandController::Update(const mjModel* m, mjData* d) {
  // Attached to d's state on first use, and again whenever d's time has gone back (mj_resetData,
  // a keyframe, mj_setState): the reference always starts at the object pose of the state it runs on.
  if (!reset_ || d->time < last_time_) Reset(d);
  last_time_ = d->time;
  if (d->time + 1e-9 < next_update_) return false;
  if (pipeline_) {
    // The command of the state one period ago takes effect now; the next update works on this
    // instant's state (its reference computed here while the last one may still be distributing).
    pipeline_->Prepare(m, d);
    if (pipeline_->Collect(&command_, &published_)) Apply(command_, d);
    pipeline_->Launch();
  } else {
    overlapped_->Run(m, d, &command_);
    Apply(command_, d);
  }
  // The next update: one period on, or as many as have passed (a bounded step for any rate).
  const double period = 1.0 / update_->settings().rate;
  next_update_ += (std::floor((d->time + 1e-9 - next_update_) / period) + 1.0) * period;
  return true;
}

void HandController::UpdateNow(const mjModel* m, mjData* d) {
  if (!reset_ || d->time < last_time_) Reset(d);
  last_time_ = d->time;
  if (pipeline_) {
    pipeline_->Drop();
    inputs_.Capture(m, d, update_->plant());
    update_->Compute(inputs_, &command_);
    published_ = update_->report();
  } else {
    overlapped_->Run(m, d, &command_);
  }
  Apply(command_, d);
}

}  // namespace biomorph
