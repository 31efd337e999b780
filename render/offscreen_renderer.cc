#include "render/offscreen_renderer.h"

#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <utility>

namespace biomorph {

namespace {

OffscreenContextOptions ContextOptions(const RenderOptions& o) {
  OffscreenContextOptions c;
  c.width = o.width;
  c.height = o.height;
  c.samples = o.samples;
  c.font_scale = o.font_scale;
  return c;
}

}  // namespace

OffscreenRenderer::OffscreenRenderer(const mjModel* m, const RenderOptions& options)
    : context_((m != nullptr ? m : throw std::invalid_argument("OffscreenRenderer: the model is null")),
               ContextOptions(options)),
      camera_(MakeCamera(m, options.camera)),
      nbody_(m->nbody), ngeom_(m->ngeom), nmesh_(m->nmesh), ntex_(m->ntex), ncam_(m->ncam) {
  if (options.max_geoms <= 0) {
    throw std::invalid_argument("OffscreenRenderer: max_geoms = " + std::to_string(options.max_geoms) +
                                " must be > 0");
  }
  mjv_defaultOption(&vis_options_);
  mjv_defaultScene(&scene_);
  mjv_makeScene(m, &scene_, options.max_geoms);
  scene_.flags[mjRND_SHADOW] = options.shadows ? 1 : 0;
  scene_.flags[mjRND_REFLECTION] = options.reflections ? 1 : 0;
  scene_.flags[mjRND_SKYBOX] = options.skybox ? 1 : 0;
  const size_t bytes = static_cast<size_t>(width()) * static_cast<size_t>(height()) * 3;
  bottom_up_.assign(bytes, 0);
  rgb_.assign(bytes, 0);
}

OffscreenRenderer::~OffscreenRenderer() { mjv_freeScene(&scene_); }

void OffscreenRenderer::AddOverlay(std::shared_ptr<Overlay> overlay) {
  if (!overlay) throw std::invalid_argument("OffscreenRenderer::AddOverlay: null overlay");
  overlays_.push_back(std::move(overlay));
}

const std::vector<uint8_t>& OffscreenRenderer::Render(const mjModel* m, mjData* d) {
  if (m == nullptr || d == nullptr) throw std::invalid_argument("OffscreenRenderer::Render: null model or data");
  if (m->nbody != nbody_ || m->ngeom != ngeom_ || m->nmesh != nmesh_ || m->ntex != ntex_ || m->ncam != ncam_) {
    throw std::invalid_argument("OffscreenRenderer::Render: the model differs from the one the renderer was made for");
  }
  context_.MakeCurrent();
  mjv_updateScene(m, d, &vis_options_, nullptr, &camera_, mjCAT_ALL, &scene_);
  for (const auto& overlay : overlays_) {
    if (overlay->enabled()) overlay->AddGeoms(m, d, &scene_);
  }
  const mjrRect viewport = {0, 0, width(), height()};
  mjr_render(viewport, &scene_, context_.mjr());
  texts_.clear();
  for (const auto& overlay : overlays_) {
    if (overlay->enabled()) overlay->AddText(m, d, &texts_);
  }
  for (const OverlayText& t : texts_) {
    mjr_overlay(t.font, t.gridpos, viewport, t.left.c_str(), t.right.empty() ? nullptr : t.right.c_str(),
                context_.mjr());
  }
  for (const auto& overlay : overlays_) {
    if (overlay->enabled()) overlay->Draw2D(m, scene_, viewport, context_.mjr());
  }
  mjr_readPixels(bottom_up_.data(), nullptr, viewport, context_.mjr());
  if (const int err = mjr_getError()) {
    throw std::runtime_error("OffscreenRenderer::Render: OpenGL error 0x" + [err] {
      char buf[16];
      std::snprintf(buf, sizeof buf, "%04x", static_cast<unsigned>(err));
      return std::string(buf);
    }());
  }
  // mjr_readPixels follows OpenGL: row 0 is the bottom of the image. Flip to top-down.
  const size_t row = static_cast<size_t>(width()) * 3;
  const int h = height();
  for (int r = 0; r < h; ++r) {
    std::memcpy(rgb_.data() + static_cast<size_t>(r) * row, bottom_up_.data() + static_cast<size_t>(h - 1 - r) * row,
                row);
  }
  return rgb_;
}

}  // namespace biomorph
