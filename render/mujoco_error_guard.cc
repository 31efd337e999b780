#include "render/mujoco_error_guard.h"

#include <stdexcept>
#include <string>

namespace biomorph {

namespace {
void ThrowMujocoError(const char* msg) { throw std::runtime_error(std::string("MuJoCo error: ") + msg); }
}  // namespace

MujocoErrorGuard::MujocoErrorGuard() : previous_(mju_user_error) { mju_user_error = &ThrowMujocoError; }

MujocoErrorGuard::~MujocoErrorGuard() { mju_user_error = previous_; }

}  // namespace biomorph
