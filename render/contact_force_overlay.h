#pragma once
// Contact force arrows: one arrow per contact at its contact point along the force applied to the
// body, scaled, coloured by ContactForceMargin (green: well inside the bounds, red: at a bound,
// magenta: violated). The caller fills contacts() before each Render (plain numbers; the plugin's
// query interface will feed it).

#include <limits>
#include <vector>

#include "plugin/mujoco/bound_color.h"
#include "render/overlay.h"
#include "plugin/mujoco/scene_geoms.h"

namespace biomorph {

struct ContactForceArrow {
  Point3 point = {0, 0, 0};   // contact point, world frame (m)
  Point3 force = {0, 0, 0};   // force on the body, world frame (N)
  Point3 normal = {0, 0, 1};  // unit contact normal into that body (for the fmin bound)
  double fmin = 0;            // lower bound of the normal force (N)
  double fmax = std::numeric_limits<double>::infinity();  // upper bound of the force module (N)
};

class ContactForceOverlay : public Overlay {
 public:
  struct Style {
    double length_per_newton = 0.01;  // arrow length (m) per newton
    double width = 0.004;             // shaft width (m)
    double margin_scale = 1.0;        // N; normalises the margin when fmax is infinite
    float alpha = 1.0f;
  };

  ContactForceOverlay() = default;
  explicit ContactForceOverlay(const Style& style) : style_(style) {}

  std::vector<ContactForceArrow>& contacts() { return contacts_; }
  Style& style() { return style_; }

  // Arrows that did not fit into the scene during the last AddGeoms (scene full).
  int dropped() const { return dropped_; }

  void AddGeoms(const mjModel* m, const mjData* d, mjvScene* scn) override;

 private:
  Style style_;
  std::vector<ContactForceArrow> contacts_;
  int dropped_ = 0;
};

}  // namespace biomorph
