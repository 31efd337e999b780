#pragma once
// Renders MuJoCo states to RGB images without a display: an OffscreenContext, an mjvScene, a camera
// and a list of overlays. Images are top-down (row 0 is the top of the picture), 3 bytes per pixel.

#include <cstdint>
#include <memory>
#include <vector>

#include <mujoco/mujoco.h>

#include "render/camera_spec.h"
#include "render/offscreen_context.h"
#include "render/overlay.h"

namespace biomorph {

struct RenderOptions {
  int width = 0;       // 0: the model's <visual><global offwidth>
  int height = 0;      // 0: the model's <visual><global offheight>
  int samples = -1;    // multisamples; -1: the model's <visual><quality offsamples>
  int font_scale = mjFONTSCALE_150;
  int max_geoms = 10000;  // capacity of the mjvScene (model geoms, decorations and overlay geoms)
  CameraSpec camera;      // default: the free camera MuJoCo derives from the model
  // Rendering effects (mjvScene flags). Software rendering is slow: switching shadows and
  // reflections off roughly halves the time per frame of a textured, shadowed scene.
  bool shadows = true;      // mjRND_SHADOW
  bool reflections = true;  // mjRND_REFLECTION
  bool skybox = true;       // mjRND_SKYBOX
};

class OffscreenRenderer {
 public:
  // Builds the render context for m (textures and meshes are uploaded now). Throws on a bad
  // option (unknown camera, invalid size) or when OSMesa / MuJoCo's renderer fails.
  explicit OffscreenRenderer(const mjModel* m, const RenderOptions& options = {});
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  // Renders the state d of m (the model given to the constructor, or one of identical structure):
  // mjv_updateScene, overlays' geoms, mjr_render, overlays' text, overlays' 2-D drawing,
  // mjr_readPixels, vertical flip.
  // Returns width()*height()*3 bytes, top-down RGB; the reference stays valid until the next call.
  // Allocates nothing after the first call (beyond what overlays do).
  const std::vector<uint8_t>& Render(const mjModel* m, mjData* d);

  // Overlays are applied in insertion order; the renderer shares ownership.
  void AddOverlay(std::shared_ptr<Overlay> overlay);
  void ClearOverlays() { overlays_.clear(); }

  int width() const { return context_.width(); }
  int height() const { return context_.height(); }
  mjvCamera& camera() { return camera_; }
  mjvOption& vis_options() { return vis_options_; }  // MuJoCo's visualisation flags (mjVIS_*)
  mjvScene& scene() { return scene_; }               // as left by the last Render()
  const std::vector<uint8_t>& rgb() const { return rgb_; }

 private:
  OffscreenContext context_;
  mjvScene scene_;
  mjvCamera camera_;
  mjvOption vis_options_;
  std::vector<std::shared_ptr<Overlay>> overlays_;
  std::vector<OverlayText> texts_;
  std::vector<uint8_t> bottom_up_;  // mjr_readPixels output, rows bottom-up
  std::vector<uint8_t> rgb_;        // returned image, rows top-down
  mjtSize nbody_, ngeom_, nmesh_, ntex_, ncam_;  // structure of the model the context was made for
};

}  // namespace biomorph
