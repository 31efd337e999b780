#pragma once
// The overlay mechanism of OffscreenRenderer: things drawn on top of MuJoCo's own scene.
// An overlay may add 3-D geoms to the mjvScene (after mjv_updateScene, before mjr_render), text
// blocks drawn with mjr_overlay after mjr_render, and 2-D elements in pixels (mjr_rectangle,
// mjr_label) after the texts. Each overlay can be switched off.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace biomorph {

// One mjr_overlay call: two text columns at a corner of the image ('\n' separates lines).
struct OverlayText {
  int gridpos = mjGRID_TOPLEFT;  // mjtGridPos
  std::string left;
  std::string right;
  int font = mjFONT_NORMAL;      // mjtFont
};

class Overlay {
 public:
  virtual ~Overlay() = default;

  // Adds or modifies abstract geoms in scn. Must respect scn->maxgeom (see scene_geoms.h).
  virtual void AddGeoms(const mjModel* /*m*/, const mjData* /*d*/, mjvScene* /*scn*/) {}
  // Appends text blocks to draw after the 3-D scene.
  virtual void AddText(const mjModel* /*m*/, const mjData* /*d*/, std::vector<OverlayText>* /*out*/) {}
  // Draws in pixels over the rendered image (viewport: the whole image, OpenGL's bottom-up rows);
  // scn is the scene just rendered, its camera the projection used.
  virtual void Draw2D(const mjModel* /*m*/, const mjvScene& /*scn*/, const mjrRect& /*viewport*/,
                      const mjrContext* /*con*/) {}

  bool enabled() const { return enabled_; }
  void set_enabled(bool on) { enabled_ = on; }

 private:
  bool enabled_ = true;
};

// An overlay that calls fn(scn) to add geoms: the simplest hook, e.g.
//   renderer.AddOverlay(MakeSceneHook([&](mjvScene* scn) { AddArrow(scn, a, b, 0.005, rgba); }));
std::shared_ptr<Overlay> MakeSceneHook(std::function<void(mjvScene*)> fn);

}  // namespace biomorph
