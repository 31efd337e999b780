#pragma once
// While alive, MuJoCo errors (mju_error) throw std::runtime_error instead of exiting the process.

#include <mujoco/mujoco.h>

namespace biomorph {

// Scoped MuJoCo log handler (mju_setLogHandler): a message of level mjLOG_ERROR throws
// std::runtime_error("MuJoCo error: <message>"); warnings and info messages go to the handler that
// was active before, unchanged. The previous handler is restored on destruction. MuJoCo's log
// handler is global, so the guard is not thread-safe: use it only around set-up calls such as
// mjr_makeContext, never around per-step code, and not while other threads run MuJoCo.
class MujocoErrorGuard {
 public:
  MujocoErrorGuard();
  ~MujocoErrorGuard();
  MujocoErrorGuard(const MujocoErrorGuard&) = delete;
  MujocoErrorGuard& operator=(const MujocoErrorGuard&) = delete;

 private:
  mjfLogHandler previous_;
};

}  // namespace biomorph
