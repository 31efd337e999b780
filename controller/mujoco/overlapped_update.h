// The instantaneous control loop's update (settings.delay = none) on two threads: the force
// distribution's factorisation (ControlUpdate::Factor, about three quarters of the update's work)
// runs on a background worker while the calling thread finishes the reference beside it (J_c' q',
// the reference accelerations, FB); the calling thread then solves for the forces and commands.
//
//   calling thread:  capture, BeginReference (J_c, G) | EndReference ......... | Finish
//   worker:                                           | Factor ..................|
//
// The halves touch disjoint members (control_update.h), so the command is bitwise the one of
// ControlUpdate::Compute; `threaded` = false runs the same halves on the calling thread.
#pragma once

#include <memory>

#include "controller/mujoco/background_worker.h"
#include "controller/mujoco/control_inputs.h"
#include "controller/mujoco/control_update.h"

namespace biomorph {

class OverlappedUpdate {
 public:
  OverlappedUpdate(ControlUpdate* update, const mjModel* m, bool threaded);
  ~OverlappedUpdate();
  OverlappedUpdate(const OverlappedUpdate&) = delete;
  OverlappedUpdate& operator=(const OverlappedUpdate&) = delete;

  // Captures d (after mj_step1 or mj_forward), runs one update on it and writes its command. No
  // allocation, no exception.
  void Run(const mjModel* m, const mjData* d, ControlCommand* command);

 private:
  ControlUpdate* update_;
  ControlInputs inputs_;
  ReferenceResult reference_;
  std::unique_ptr<BackgroundWorker> worker_;  // null: not threaded
};

}  // namespace biomorph
