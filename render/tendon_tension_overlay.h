#pragma once
// Tendons coloured by their tension's margin to its bounds in newtons (BoundMargin, MarginColor:
// red with no margin left, yellow at 1 N, green at 2 N or more, magenta violated), the same map as
// the contact force arrows. The caller fills tensions() before each Render.

#include <limits>
#include <vector>

#include "plugin/mujoco/bound_color.h"
#include "render/overlay.h"

namespace biomorph {

struct TendonTension {
  int tendon_id = -1;   // MuJoCo tendon id
  double tension = 0;   // N
  double tmin = 0;      // N
  double tmax = std::numeric_limits<double>::infinity();  // N
};

class TendonTensionOverlay : public Overlay {
 public:
  explicit TendonTensionOverlay(float alpha = 1.0f) : alpha_(alpha) {}

  std::vector<TendonTension>& tensions() { return tensions_; }

  void AddGeoms(const mjModel* m, const mjData* d, mjvScene* scn) override;

 private:
  float alpha_;
  std::vector<TendonTension> tensions_;
};

}  // namespace biomorph
