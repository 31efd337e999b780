#pragma once
// While alive, MuJoCo errors (mju_error) throw std::runtime_error instead of exiting the process.

#include <mujoco/mujoco.h>

namespace biomorph {

// Scoped replacement of mju_user_error by a handler that throws std::runtime_error(message).
// The previous handler is restored on destruction. Not thread-safe (mju_user_error is global);
// use only around set-up calls such as mjr_makeContext, never around per-step code.
class MujocoErrorGuard {
 public:
  MujocoErrorGuard();
  ~MujocoErrorGuard();
  MujocoErrorGuard(const MujocoErrorGuard&) = delete;
  MujocoErrorGuard& operator=(const MujocoErrorGuard&) = delete;

 private:
  void (*previous_)(const char*);
};

}  // namespace biomorph
