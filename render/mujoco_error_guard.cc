#include "render/mujoco_error_guard.h"

#include <stdexcept>
#include <string>

namespace biomorph {

namespace {

// The handler that was active before the outermost live guard: it receives what is not an error.
mjfLogHandler g_forward = nullptr;

void GuardHandler(const mjLogMessage* msg) {
  if (msg->level == mjLOG_ERROR) {
    std::string text = "MuJoCo error: ";
    if (msg->func != nullptr) text += std::string(msg->func) + ": ";
    text += msg->subject;
    throw std::runtime_error(text);
  }
  if (g_forward != nullptr) g_forward(msg);
}

}  // namespace

MujocoErrorGuard::MujocoErrorGuard() : previous_(mju_setLogHandler(&GuardHandler)) {
  // A nested guard finds GuardHandler installed already and keeps forwarding where the outer one does.
  if (previous_ != &GuardHandler) g_forward = previous_;
}

MujocoErrorGuard::~MujocoErrorGuard() { mju_setLogHandler(previous_); }

}  // namespace biomorph
