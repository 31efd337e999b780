#include "render/offscreen_context.h"

#include <GL/osmesa.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "render/mujoco_error_guard.h"
#include "render/mujoco_gl_loader.h"

namespace biomorph {

struct OffscreenContext::OsMesa {
  OSMesaContext ctx = nullptr;
  std::vector<unsigned char> buffer;  // OSMesa's own RGBA colour buffer (the default framebuffer)
};

namespace {

std::string SizeText(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

}  // namespace

OffscreenContext::OffscreenContext(const mjModel* m, const OffscreenContextOptions& options)
    : osmesa_(std::make_unique<OsMesa>()) {
  mjr_defaultContext(&con_);
  if (m == nullptr) throw std::invalid_argument("OffscreenContext: the model is null");
  width_ = options.width > 0 ? options.width : m->vis.global.offwidth;
  height_ = options.height > 0 ? options.height : m->vis.global.offheight;
  if (options.width < 0 || options.height < 0 || width_ <= 0 || height_ <= 0) {
    throw std::invalid_argument("OffscreenContext: invalid image size " +
                                SizeText(options.width, options.height) + " (model offwidth x offheight " +
                                SizeText(m->vis.global.offwidth, m->vis.global.offheight) + ")");
  }
  const int samples = options.samples >= 0 ? options.samples : m->vis.quality.offsamples;

  osmesa_->ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 8, 8, nullptr);
  if (osmesa_->ctx == nullptr) {
    throw std::runtime_error(
        "OffscreenContext: OSMesaCreateContextExt(OSMESA_RGBA, depth 24, stencil 8, accum 8) failed "
        "(is Mesa's libOSMesa installed and working?)");
  }
  GLint max_w = 0, max_h = 0;
  osmesa_->buffer.assign(static_cast<size_t>(width_) * static_cast<size_t>(height_) * 4, 0);
  if (!OSMesaMakeCurrent(osmesa_->ctx, osmesa_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_)) {
    OSMesaDestroyContext(osmesa_->ctx);
    osmesa_->ctx = nullptr;
    throw std::runtime_error("OffscreenContext: OSMesaMakeCurrent failed for a " + SizeText(width_, height_) +
                             " buffer");
  }
  OSMesaGetIntegerv(OSMESA_MAX_WIDTH, &max_w);
  OSMesaGetIntegerv(OSMESA_MAX_HEIGHT, &max_h);
  GLint max_rb = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_rb);
  if ((max_rb > 0 && (width_ > max_rb || height_ > max_rb)) || (max_w > 0 && width_ > max_w) ||
      (max_h > 0 && height_ > max_h)) {
    OSMesaDestroyContext(osmesa_->ctx);
    osmesa_->ctx = nullptr;
    throw std::invalid_argument("OffscreenContext: image size " + SizeText(width_, height_) +
                                " exceeds the OpenGL limit (renderbuffer " + std::to_string(max_rb) +
                                ", OSMesa " + SizeText(max_w, max_h) + ")");
  }

  // mjr_makeContext sizes the offscreen framebuffer from m->vis; pass a shallow copy of the model
  // struct with the requested size (mjr_makeContext only reads it; the arrays stay the model's).
  mjModel sized = *m;
  sized.vis.global.offwidth = width_;
  sized.vis.global.offheight = height_;
  sized.vis.quality.offsamples = samples;
  try {
    SelectOsMesaForMujocoGl();
  } catch (const std::exception& e) {
    OSMesaDestroyContext(osmesa_->ctx);
    osmesa_->ctx = nullptr;
    throw std::runtime_error(std::string("OffscreenContext: ") + e.what());
  }
  try {
    MujocoErrorGuard guard;
    mjr_makeContext(&sized, &con_, options.font_scale);
    mjr_setBuffer(mjFB_OFFSCREEN, &con_);
  } catch (const std::exception& e) {
    mjr_freeContext(&con_);
    OSMesaDestroyContext(osmesa_->ctx);
    osmesa_->ctx = nullptr;
    throw std::runtime_error(std::string("OffscreenContext: mjr_makeContext failed: ") + e.what());
  }
  if (con_.currentBuffer != mjFB_OFFSCREEN || con_.offWidth != width_ || con_.offHeight != height_) {
    const std::string got = SizeText(con_.offWidth, con_.offHeight);
    mjr_freeContext(&con_);
    OSMesaDestroyContext(osmesa_->ctx);
    osmesa_->ctx = nullptr;
    throw std::runtime_error("OffscreenContext: MuJoCo could not bind a " + SizeText(width_, height_) +
                             " offscreen framebuffer (got " + got + ")");
  }
}

OffscreenContext::~OffscreenContext() {
  if (osmesa_ && osmesa_->ctx != nullptr) {
    OSMesaMakeCurrent(osmesa_->ctx, osmesa_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_);
    mjr_freeContext(&con_);
    OSMesaMakeCurrent(nullptr, nullptr, 0, 0, 0);  // unbind before destroying
    OSMesaDestroyContext(osmesa_->ctx);
  }
}

void OffscreenContext::MakeCurrent() {
  if (OSMesaGetCurrentContext() != osmesa_->ctx) {
    if (!OSMesaMakeCurrent(osmesa_->ctx, osmesa_->buffer.data(), GL_UNSIGNED_BYTE, width_, height_)) {
      throw std::runtime_error("OffscreenContext: OSMesaMakeCurrent failed");
    }
  }
  mjr_setBuffer(mjFB_OFFSCREEN, &con_);
}

}  // namespace biomorph
