#pragma once
// An OSMesa OpenGL context together with the MuJoCo render context (mjrContext) that draws into
// MuJoCo's offscreen framebuffer. No display, X server, GLX or EGL is involved: before its
// mjr_makeContext the context makes sure MuJoCo's GL loader resolves through OSMesa
// (SelectOsMesaForMujocoGl, mujoco_gl_loader.h).

#include <memory>

#include <mujoco/mujoco.h>

namespace biomorph {

struct OffscreenContextOptions {
  int width = 0;                  // offscreen buffer width in pixels; 0: the model's <visual><global offwidth>
  int height = 0;                 // offscreen buffer height; 0: the model's <visual><global offheight>
  int samples = -1;               // multisamples; -1: the model's <visual><quality offsamples>
  int font_scale = mjFONTSCALE_150;  // mjtFontScale used by mjr_overlay text
};

// RAII owner of an OSMesa context, its colour buffer and an mjrContext made for one model.
// The offscreen framebuffer is bound (mjr_setBuffer(mjFB_OFFSCREEN)) after construction.
// Construction throws std::runtime_error with the reason if OSMesa or MuJoCo's renderer fails
// (the MuJoCo error handler is replaced by a throwing one only while the context is made).
// Several contexts may exist at once; MakeCurrent() selects one for the calling thread.
class OffscreenContext {
 public:
  OffscreenContext(const mjModel* m, const OffscreenContextOptions& options = {});
  ~OffscreenContext();
  OffscreenContext(const OffscreenContext&) = delete;
  OffscreenContext& operator=(const OffscreenContext&) = delete;

  // Makes this OSMesa context current on the calling thread and binds the offscreen framebuffer.
  void MakeCurrent();

  int width() const { return width_; }
  int height() const { return height_; }
  mjrContext* mjr() { return &con_; }
  const mjrContext* mjr() const { return &con_; }

 private:
  struct OsMesa;                   // hides <GL/osmesa.h> from users of this header
  std::unique_ptr<OsMesa> osmesa_;
  mjrContext con_;
  int width_ = 0;
  int height_ = 0;
};

}  // namespace biomorph
