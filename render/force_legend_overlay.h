#pragma once
// A legend in the bottom-right corner of the image for the contact force arrows and the margin
// colours: a bar as long as the arrow of a round force (1, 2 or 5 times a power of ten newtons,
// the longest that fits) drawn at the depth of the model's centre (<statistic center>), labelled
// with that force and the arrows' scale; and the colour map of bound_color.h (magenta violated,
// red at 0 N, yellow, green from kMarginColorScale N) with its newtons. The arrows' scale is read
// from the model each frame (ForceArrowScale in plugin/mujoco/visualize.h), as the arrows are.

#include "render/overlay.h"

namespace biomorph {

// Pixels per metre, in an image `height` pixels tall, of a length across the view at the depth of
// p_W for an OpenGL camera of a rendered scene (perspective or orthographic). 0 behind the camera.
double PixelsPerMetre(const mjvGLCamera& camera, const double p_W[3], int height);

// The largest round force (1, 2 or 5 x 10^k N) whose bar, pixels_per_newton long per newton, is at
// most max_pixels long; 0 when either argument is not finite and > 0.
double LegendForce(double pixels_per_newton, double max_pixels);

class ForceLegendOverlay : public Overlay {
 public:
  // Which parts to draw: the force bar (the arrows are on) and the colour map (arrows or tendon colours on).
  ForceLegendOverlay(bool force_bar, bool colour_map) : force_bar_(force_bar), colour_map_(colour_map) {}

  void Draw2D(const mjModel* m, const mjvScene& scn, const mjrRect& viewport, const mjrContext* con) override;

  // What the last Draw2D drew (pixels, OpenGL's bottom-up rows): the whole legend, the force bar
  // (width 0 when none) and the force it stands for (N).
  const mjrRect& box() const { return box_; }
  const mjrRect& bar() const { return bar_; }
  double force() const { return force_; }

 private:
  bool force_bar_, colour_map_;
  mjrRect box_ = {0, 0, 0, 0}, bar_ = {0, 0, 0, 0};
  double force_ = 0;
};

}  // namespace biomorph
