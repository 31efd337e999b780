#pragma once
// A text line in a corner of the image: simulated time and, when set, the tracking error.

#include <limits>
#include <utility>
#include <string>
#include <vector>

#include "render/overlay.h"

namespace biomorph {

// "t = 1.234 s" or "t = 1.234 s   tracking error = 2.5e-03" (error printed with 2 significant
// digits in scientific notation; omitted when NaN).
std::string FormatStatusLine(double time, double tracking_error);

class StatusTextOverlay : public Overlay {
 public:
  explicit StatusTextOverlay(int gridpos = mjGRID_TOPLEFT) : gridpos_(gridpos) {}

  // Set before each Render; NaN hides the error part.
  void set_tracking_error(double e) { tracking_error_ = e; }
  // An extra line under the status line (empty: none).
  void set_extra(std::string text) { extra_ = std::move(text); }

  void AddText(const mjModel* m, const mjData* d, std::vector<OverlayText>* out) override;

 private:
  int gridpos_;
  double tracking_error_ = std::numeric_limits<double>::quiet_NaN();
  std::string extra_;
};

}  // namespace biomorph
