#include "render/tendon_tension_overlay.h"

#include <stdexcept>
#include <string>

#include "plugin/mujoco/scene_geoms.h"

namespace biomorph {

void TendonTensionOverlay::AddGeoms(const mjModel* m, const mjData*, mjvScene* scn) {
  for (const TendonTension& t : tensions_) {
    if (t.tendon_id < 0 || t.tendon_id >= m->ntendon) {
      throw std::out_of_range("TendonTensionOverlay: tendon_id " + std::to_string(t.tendon_id) +
                              " is not a tendon of the model (ntendon = " + std::to_string(m->ntendon) + ")");
    }
    RecolorTendon(scn, t.tendon_id, MarginColor(BoundMargin(t.tension, t.tmin, t.tmax), kMarginColorScale, alpha_));
  }
}

}  // namespace biomorph
