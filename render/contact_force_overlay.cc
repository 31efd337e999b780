#include "render/contact_force_overlay.h"

namespace biomorph {

void ContactForceOverlay::AddGeoms(const mjModel*, const mjData*, mjvScene* scn) {
  dropped_ = 0;
  for (const ContactForceArrow& c : contacts_) {
    const double margin = ContactForceMargin(c.force, c.normal, c.fmin, c.fmax, style_.margin_scale);
    const bool zero = c.force[0] == 0 && c.force[1] == 0 && c.force[2] == 0;
    if (zero) continue;  // nothing to draw
    if (!AddForceArrow(scn, c.point, c.force, style_.length_per_newton, style_.width,
                       MarginColor(margin, style_.alpha))) {
      ++dropped_;
    }
  }
}

}  // namespace biomorph
