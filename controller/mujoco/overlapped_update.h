// The instantaneous control loop's update (settings.delay = none) on two threads: the rest of the
// reference (ControlUpdate::EndReference: J_c' q', the reference accelerations, FB, on the
// update's scratch data) runs on a background worker while the calling thread factors the force
// distribution (ControlUpdate::Factor, nearly three fifths of the update's instructions); the calling
// thread then solves for the forces and commands.
//
//   calling thread:  capture, BeginReference (trajectory, G) | Factor ..................... | Finish
//   worker:                                                  | EndReference ... | Prepare |
//
// The worker then prepares the physics step's implicit system (PrepareImplicitStep: A's assembly
// and factor, which mj_step2 would otherwise do at its start; bitwise the same step), touching
// only the plugins' data, which neither half of the update reads.
//
// Before the update, Step1 runs mj_step1 with the worker evaluating half of the plugin's contacts
// (SetContactEvaluationRunner, plugin/mujoco/evaluation_runner.h: bitwise the same forces); the
// calling thread evaluates the other half and the rest of the step.
//
// The distribution's matrices, which Finish reads, stay in the calling thread's cache; the worker
// reads the captured inputs and G and hands over FB and a few vectors. The halves touch disjoint
// members (control_update.h), so the command is bitwise the one of ControlUpdate::Compute;
// `threaded` = false runs the same halves on the calling thread. The object's trajectory is only
// ever evaluated on the calling thread (in BeginReference).
#pragma once

#include <atomic>
#include <memory>

#include "controller/mujoco/background_worker.h"
#include "controller/mujoco/control_inputs.h"
#include "controller/mujoco/control_update.h"
#include "plugin/mujoco/evaluation_runner.h"

namespace biomorph {

class OverlappedUpdate final : private EvaluationRunner {
 public:
  OverlappedUpdate(ControlUpdate* update, const mjModel* m, bool threaded);
  ~OverlappedUpdate();
  OverlappedUpdate(const OverlappedUpdate&) = delete;
  OverlappedUpdate& operator=(const OverlappedUpdate&) = delete;

  // Captures d (after mj_step1 or mj_forward), runs one update on it and writes its command; d's
  // implicit step is prepared (PrepareImplicitStep) when the worker ran. No allocation, no exception.
  void Run(const mjModel* m, mjData* d, ControlCommand* command);
  // mj_step1(m, d), the worker (when threaded) evaluating half of the contacts. No allocation, no
  // exception.
  void Step1(const mjModel* m, mjData* d);

 private:
  // EvaluationRunner: half 0 here, half 1 offered to the worker while it helps (Step1).
  void RunHalves(Part part, void* context) override;
  // The worker's job: helping with mj_step1's evaluations (helping_), or the update's reference
  // and the step's preparation.
  void Job();
  void Help();

  ControlUpdate* update_;
  ControlInputs inputs_;
  ReferenceResult reference_;
  std::unique_ptr<BackgroundWorker> worker_;  // null: not threaded
  mjData* step_data_ = nullptr;  // the step the worker prepares, set before each Start
  // The hand-over of an evaluation batch's second half: helping_ is set before the Start that lets
  // the worker help and cleared when mj_step1 returns. Each posted half has the next number: part_
  // and context_ are written before posted_ is raised to it, and whichever side first raises
  // claimed_ to it runs it (the worker raises done_ after).
  bool help_job_ = false;  // the job Start hands over: helping (Step1) or the update's (Run)
  std::atomic<bool> helping_{false};
  std::atomic<unsigned> posted_{0}, claimed_{0}, done_{0};
  Part part_ = nullptr;
  void* context_ = nullptr;
};

}  // namespace biomorph
