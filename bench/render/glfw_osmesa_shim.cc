// LD_PRELOAD shim for benchmarking Debian's mujoco-record without an X display: the four GLFW
// calls record.cc makes (glfwInit, glfwWindowHint, glfwCreateWindow, glfwMakeContextCurrent)
// are answered with an OSMesa context and buffer of the requested window size. Benchmark use only.
#include <GL/osmesa.h>

#include <cstdlib>

namespace {
struct ShimWindow {
  OSMesaContext ctx;
  int width, height;
  unsigned char* buffer;
};
}  // namespace

extern "C" {

int glfwInit(void) { return 1; }

void glfwWindowHint(int, int) {}

void* glfwCreateWindow(int width, int height, const char*, void*, void*) {
  if (width <= 0 || height <= 0) return nullptr;
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (ctx == nullptr) return nullptr;
  auto* w = static_cast<ShimWindow*>(std::malloc(sizeof(ShimWindow)));
  auto* buffer = static_cast<unsigned char*>(std::calloc(static_cast<size_t>(width) * height, 4));
  if (w == nullptr || buffer == nullptr) {
    std::free(w);
    std::free(buffer);
    OSMesaDestroyContext(ctx);
    return nullptr;
  }
  *w = ShimWindow{ctx, width, height, buffer};
  return w;
}

void glfwMakeContextCurrent(void* window) {
  auto* w = static_cast<ShimWindow*>(window);
  if (w != nullptr) OSMesaMakeCurrent(w->ctx, w->buffer, GL_UNSIGNED_BYTE, w->width, w->height);
}

void glfwTerminate(void) {}

}  // extern "C"
