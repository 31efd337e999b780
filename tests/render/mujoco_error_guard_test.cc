#include "render/mujoco_error_guard.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace biomorph {
namespace {

void Previous(const char*) {}

TEST(MujocoErrorGuard, MujocoErrorsThrowWhileAliveAndTheHandlerIsRestored) {
  mju_user_error = &Previous;
  {
    MujocoErrorGuard guard;
    EXPECT_NE(mju_user_error, &Previous);
    try {
      mju_error_s("bad value %s", "xyz");  // raised inside libmujoco
      FAIL() << "mju_error returned";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("bad value xyz"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(mju_user_error, &Previous);
  mju_user_error = nullptr;
}

}  // namespace
}  // namespace biomorph
