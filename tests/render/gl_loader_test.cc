// MuJoCo's GL loader takes its OpenGL functions from OSMesa for biomorph's renderer, also when a
// process has EGL or GLX loaded (mujoco_gl_loader.h). The loader decides once per process, so each
// case runs in a fresh process: gtest's "threadsafe" death-test style re-executes this program.
#include <dlfcn.h>
#include <GL/osmesa.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "render/mujoco_error_guard.h"
#include "render/mujoco_gl_loader.h"
#include "render/offscreen_renderer.h"
#include "tests/render/test_scene.h"

namespace biomorph {
namespace {

// Runs `body` in a fresh process; it returns what went wrong, or "" (exit status 0).
void InFreshProcess(const std::function<std::string()>& body) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        std::string why;
        try {
          why = body();
        } catch (const std::exception& e) {
          why = std::string("exception: ") + e.what();
        }
        if (!why.empty()) std::fprintf(stderr, "%s\n", why.c_str());
        std::_Exit(why.empty() ? 0 : 1);
      },
      testing::ExitedWithCode(0), "");
}

bool Available(const char* library) {
  void* h = ::dlopen(library, RTLD_LAZY | RTLD_LOCAL);
  if (h != nullptr) ::dlclose(h);
  return h != nullptr;
}

std::string LoadGlobally(const char* library) {
  return ::dlopen(library, RTLD_NOW | RTLD_GLOBAL) != nullptr ? "" : std::string("dlopen: ") + ::dlerror();
}

std::string Expect(bool ok, const std::string& what) { return ok ? "" : what; }

// Renders tests/render/scene.xml through camera "front": "" when the sphere is red at its projection
// and the floor grey, as with a working context.
std::string RenderTheTestScene() {
  test::Scene s;
  RenderOptions o;
  o.camera.name = "front";
  OffscreenRenderer r(s.m, o);
  const auto& rgb = r.Render(s.m, s.d);
  const auto uv = test::Project(s.m, s.d, s.Id(mjOBJ_CAMERA, "front"), s.d->geom_xpos + 3 * s.Id(mjOBJ_GEOM, "ball"),
                                r.width(), r.height());
  const test::Pixel ball = test::At(rgb, r.width(), static_cast<int>(uv[1]), static_cast<int>(uv[0]));
  const test::Pixel floor = test::At(rgb, r.width(), r.height() - 2, r.width() / 2);
  if (!test::RedDominant(ball)) return "the sphere is not red: " + std::to_string(ball.r) + " " + std::to_string(ball.g);
  if (floor.r < 40 || std::abs(floor.r - floor.b) > 8) return "the floor is not grey: " + std::to_string(floor.r);
  return "";
}

std::string Env() {
  const char* v = std::getenv("MUJOCO_GL");
  return v != nullptr ? v : "(unset)";
}

TEST(MujocoGlLoader, APlainProcessUsesOsMesaAndTheEnvironmentIsLeftAlone) {
  InFreshProcess([] {
    ::unsetenv("MUJOCO_GL");
    if (PredictMujocoGlPlatform() != GlPlatform::kOsMesa) {
      return std::string("predicted ") + GlPlatformName(PredictMujocoGlPlatform());
    }
    std::string why = RenderTheTestScene();
    if (why.empty()) why = Expect(std::getenv("MUJOCO_GL") == nullptr, "MUJOCO_GL was set: " + Env());
    return why;
  });
}

// The situation the selection exists for: with libEGL in the global symbol table MuJoCo's loader
// takes eglGetProcAddress and fails without an EGL context ("gladLoadGL error").
TEST(MujocoGlLoader, MujocoAloneFailsWhenLibEglIsLoaded) {
  if (!Available("libEGL.so.1")) GTEST_SKIP() << "no libEGL.so.1 on this machine";
  InFreshProcess([] {
    ::unsetenv("MUJOCO_GL");
    std::string why = LoadGlobally("libEGL.so.1");
    if (!why.empty()) return why;
    if (PredictMujocoGlPlatform() != GlPlatform::kEgl) return std::string("libEGL loaded, but EGL not predicted");
    test::Scene s;
    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
    std::vector<unsigned char> buffer(64 * 64 * 4);
    if (ctx == nullptr || !OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, 64, 64)) return std::string("OSMesa");
    mjrContext con;
    mjr_defaultContext(&con);
    try {
      MujocoErrorGuard guard;
      mjr_makeContext(s.m, &con, mjFONTSCALE_100);
      why = "mjr_makeContext succeeded with MuJoCo's loader on EGL";
    } catch (const std::runtime_error& e) {
      why = Expect(std::strstr(e.what(), "gladLoadGL") != nullptr, std::string("unexpected error: ") + e.what());
    }
    mjr_freeContext(&con);
    OSMesaDestroyContext(ctx);
    return why;
  });
}

TEST(MujocoGlLoader, WithLibEglLoadedTheRendererSelectsOsMesa) {
  if (!Available("libEGL.so.1")) GTEST_SKIP() << "no libEGL.so.1 on this machine";
  InFreshProcess([] {
    ::unsetenv("MUJOCO_GL");
    std::string why = LoadGlobally("libEGL.so.1");
    if (why.empty()) why = RenderTheTestScene();
    if (why.empty()) why = Expect(Env() == "osmesa", "MUJOCO_GL is " + Env());
    if (why.empty()) why = Expect(PredictMujocoGlPlatform() == GlPlatform::kOsMesa, "OSMesa not predicted");
    return why;
  });
}

// MUJOCO_GL naming a loaded platform other than OSMesa is the user's explicit choice: a clear error,
// before MuJoCo's loader has decided, so the process can still render once MUJOCO_GL is fixed.
void ExpectExplicitChoiceRejected(const char* library, const char* mujoco_gl, const char* platform) {
  if (!Available(library)) GTEST_SKIP() << "no " << library << " on this machine";
  InFreshProcess([=] {
    ::setenv("MUJOCO_GL", mujoco_gl, 1);
    std::string why = LoadGlobally(library);
    if (!why.empty()) return why;
    test::Scene s;
    try {
      OffscreenRenderer r(s.m);
      return std::string("no error with MUJOCO_GL=") + mujoco_gl;
    } catch (const std::runtime_error& e) {
      const std::string text = e.what();
      if (text.find(platform) == std::string::npos || text.find(std::string("MUJOCO_GL=") + mujoco_gl) == std::string::npos) {
        return "unclear error: " + text;
      }
    }
    ::setenv("MUJOCO_GL", "osmesa", 1);
    return RenderTheTestScene();
  });
}

TEST(MujocoGlLoader, MujocoGlEglWithLibEglLoadedIsAClearError) {
  ExpectExplicitChoiceRejected("libEGL.so.1", "egl", "EGL");
}

TEST(MujocoGlLoader, MujocoGlGlxWithLibGlxLoadedIsAClearError) {
  ExpectExplicitChoiceRejected("libGLX.so.0", "glx", "GLX");
}

// A named platform that is not in the process: MuJoCo's loader goes on to the others and finds OSMesa.
TEST(MujocoGlLoader, ANamedPlatformThatIsNotLoadedFallsBackToOsMesa) {
  InFreshProcess([] {
    ::setenv("MUJOCO_GL", "egl", 1);
    if (PredictMujocoGlPlatform() != GlPlatform::kOsMesa) return std::string("OSMesa not predicted");
    std::string why = RenderTheTestScene();
    if (why.empty()) why = Expect(Env() == "egl", "MUJOCO_GL was changed to " + Env());
    return why;
  });
}

}  // namespace
}  // namespace biomorph
