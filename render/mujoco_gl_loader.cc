#include "render/mujoco_gl_loader.h"

#include <dlfcn.h>
#include <link.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>

namespace biomorph {

namespace {

std::atomic<bool> g_osmesa_chosen{false};
std::mutex g_select_mutex;

const char* ProcAddressSymbol(GlPlatform p) {
  switch (p) {
    case GlPlatform::kOsMesa:
      return "OSMesaGetProcAddress";
    case GlPlatform::kEgl:
      return "eglGetProcAddress";
    case GlPlatform::kGlx:
      return "glXGetProcAddressARB";
    case GlPlatform::kNone:
      break;
  }
  return nullptr;
}

bool StartsWith(const char* s, const char* prefix) { return std::strncmp(s, prefix, std::strlen(prefix)) == 0; }

// Step 3: the platform of the first loaded library that is one (load order, as dl_iterate_phdr gives it).
int FirstPlatformLibrary(dl_phdr_info* info, size_t, void* out) {
  const char* name = info->dlpi_name != nullptr ? info->dlpi_name : "";
  const char* slash = std::strrchr(name, '/');
  const char* base = slash != nullptr ? slash + 1 : name;
  GlPlatform p = GlPlatform::kNone;
  if (StartsWith(base, "libGLX.so") || StartsWith(base, "libGL.so")) {
    p = GlPlatform::kGlx;
  } else if (StartsWith(base, "libEGL.so")) {
    p = GlPlatform::kEgl;
  } else if (StartsWith(base, "libOSMesa.so")) {
    p = GlPlatform::kOsMesa;
  }
  *static_cast<GlPlatform*>(out) = p;
  return p != GlPlatform::kNone;  // non-zero stops the iteration
}

}  // namespace

const char* GlPlatformName(GlPlatform platform) {
  switch (platform) {
    case GlPlatform::kOsMesa:
      return "OSMesa";
    case GlPlatform::kEgl:
      return "EGL";
    case GlPlatform::kGlx:
      return "GLX";
    case GlPlatform::kNone:
      break;
  }
  return "none";
}

GlPlatform PredictMujocoGlPlatform() {
  if (void* global = ::dlopen(nullptr, RTLD_NOW)) {
    auto has = [global](GlPlatform p) { return ::dlsym(global, ProcAddressSymbol(p)) != nullptr; };
    GlPlatform choice = GlPlatform::kNone;
    if (const char* env = std::getenv("MUJOCO_GL")) {
      GlPlatform named = GlPlatform::kNone;
      if (std::strcmp(env, "osmesa") == 0) {
        named = GlPlatform::kOsMesa;
      } else if (std::strcmp(env, "egl") == 0) {
        named = GlPlatform::kEgl;
      } else if (std::strcmp(env, "glx") == 0 || std::strcmp(env, "glfw") == 0) {
        named = GlPlatform::kGlx;
      }
      if (named != GlPlatform::kNone && has(named)) choice = named;
    }
    for (GlPlatform p : {GlPlatform::kEgl, GlPlatform::kOsMesa, GlPlatform::kGlx}) {
      if (choice == GlPlatform::kNone && has(p)) choice = p;
    }
    ::dlclose(global);
    if (choice != GlPlatform::kNone) return choice;
  }
  GlPlatform first = GlPlatform::kNone;
  ::dl_iterate_phdr(&FirstPlatformLibrary, &first);
  return first;
}

void SelectOsMesaForMujocoGl() {
  if (g_osmesa_chosen.load()) return;
  std::lock_guard<std::mutex> lock(g_select_mutex);
  if (g_osmesa_chosen.load()) return;
  GlPlatform p = PredictMujocoGlPlatform();
  if (p != GlPlatform::kOsMesa && std::getenv("MUJOCO_GL") == nullptr) {
    ::setenv("MUJOCO_GL", "osmesa", 0);
    p = PredictMujocoGlPlatform();
  }
  if (p != GlPlatform::kOsMesa) {
    const char* env = std::getenv("MUJOCO_GL");
    throw std::runtime_error(std::string("MuJoCo's GL loader would take its OpenGL functions from ") +
                             GlPlatformName(p) + " (" +
                             (env != nullptr ? "MUJOCO_GL=" + std::string(env) : std::string("MUJOCO_GL unset")) +
                             "), but biomorph's renderer draws with OSMesa: set MUJOCO_GL=osmesa or unset it");
  }
  // The caller's mjr_makeContext follows at once; MuJoCo's loader then resolves through OSMesa for good.
  g_osmesa_chosen.store(true);
}

}  // namespace biomorph
