#pragma once
// Tendons coloured by tension relative to their bounds (BoundMargin: green inside, red at a bound,
// magenta violated). The caller fills tensions() before each Render.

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
  explicit TendonTensionOverlay(double margin_scale = 1.0, float alpha = 1.0f)
      : margin_scale_(margin_scale), alpha_(alpha) {}

  std::vector<TendonTension>& tensions() { return tensions_; }

  void AddGeoms(const mjModel* m, const mjData* d, mjvScene* scn) override;

 private:
  double margin_scale_;  // N; normalises the margin when tmax is infinite
  float alpha_;
  std::vector<TendonTension> tensions_;
};

}  // namespace biomorph
