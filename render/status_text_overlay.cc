#include "render/status_text_overlay.h"

#include <cmath>
#include <cstdio>

namespace biomorph {

std::string FormatStatusLine(double time, double tracking_error) {
  char buf[128];
  if (std::isnan(tracking_error)) {
    std::snprintf(buf, sizeof buf, "t = %.3f s", time);
  } else {
    std::snprintf(buf, sizeof buf, "t = %.3f s   tracking error = %.1e", time, tracking_error);
  }
  return buf;
}

void StatusTextOverlay::AddText(const mjModel*, const mjData* d, std::vector<OverlayText>* out) {
  OverlayText t;
  t.gridpos = gridpos_;
  t.left = FormatStatusLine(d->time, tracking_error_);
  if (!extra_.empty()) t.left += "\n" + extra_;
  out->push_back(std::move(t));
}

}  // namespace biomorph
