#include "render/status_text_overlay.h"

#include <cmath>
#include <cstdio>

namespace biomorph {

std::string FormatStatusLine(double time, double position_error, double orientation_error) {
  char buf[128];
  if (std::isnan(position_error)) {
    std::snprintf(buf, sizeof buf, "t = %.3f s", time);
  } else if (std::isnan(orientation_error)) {
    std::snprintf(buf, sizeof buf, "t = %.3f s   tracking error %.3f mm", time, position_error * 1e3);
  } else {
    std::snprintf(buf, sizeof buf, "t = %.3f s   tracking error %.3f mm, %.2f deg", time, position_error * 1e3,
                  orientation_error * 180.0 / M_PI);
  }
  return buf;
}

void StatusTextOverlay::AddText(const mjModel*, const mjData* d, std::vector<OverlayText>* out) {
  OverlayText t;
  t.gridpos = gridpos_;
  t.left = FormatStatusLine(d->time, position_error_, orientation_error_);
  if (!extra_.empty()) t.left += "\n" + extra_;
  out->push_back(std::move(t));
}

}  // namespace biomorph
