#include "render/mujoco_error_guard.h"

#include <gtest/gtest.h>

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace biomorph {
namespace {

// A log handler that records what reaches it (errors are recorded and then must not return to
// MuJoCo, so this one is only ever given warnings here).
std::vector<std::string> g_seen;
void Recording(const mjLogMessage* msg) { g_seen.push_back(std::to_string(msg->level) + ":" + msg->subject); }

std::string ErrorText(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(MujocoErrorGuard, MujocoErrorsThrowWhileAliveWarningsPassThroughAndTheHandlerIsRestored) {
  g_seen.clear();
  const mjfLogHandler original = mju_setLogHandler(&Recording);
  {
    MujocoErrorGuard guard;
    const std::string text = ErrorText([] { mju_error("bad value %s", "xyz"); });  // raised inside libmujoco
    EXPECT_NE(text.find("bad value xyz"), std::string::npos) << text;
    EXPECT_NE(text.find("MuJoCo error"), std::string::npos) << text;
    // An error MuJoCo raises itself, with its function name: an invalid connector type.
    mjvGeom g;
    const mjtNum a[3] = {0, 0, 0}, b[3] = {0, 0, 1};
    EXPECT_NE(ErrorText([&] { mjv_connector(&g, mjGEOM_BOX, 0.1, a, b); }).find("connector"), std::string::npos);
    mju_warning("careful %d", 7);  // not an error: goes to the handler that was active before
    {
      MujocoErrorGuard nested;
      EXPECT_NE(ErrorText([] { mju_error("inner"); }).find("inner"), std::string::npos);
      mju_warning("nested");
    }
    EXPECT_NE(ErrorText([] { mju_error("outer again"); }).find("outer again"), std::string::npos);
  }
  EXPECT_EQ(g_seen, (std::vector<std::string>{std::to_string(mjLOG_WARNING) + ":careful 7",
                                               std::to_string(mjLOG_WARNING) + ":nested"}));
  // Restored: the recording handler is active again.
  mju_warning("after");
  EXPECT_EQ(g_seen.back(), std::to_string(mjLOG_WARNING) + ":after");
  EXPECT_EQ(mju_setLogHandler(original), &Recording);
}

TEST(MujocoErrorGuard, ThrowsEvenWhenALegacyErrorCallbackIsSet) {
  // mju_user_error is MuJoCo's deprecated hook, consulted only by the default log handler.
  mju_user_error = +[](const char*) {};
  {
    MujocoErrorGuard guard;
    EXPECT_NE(ErrorText([] { mju_error("legacy"); }).find("legacy"), std::string::npos);
  }
  mju_user_error = nullptr;
}

}  // namespace
}  // namespace biomorph
