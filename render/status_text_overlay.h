#pragma once
// A text line in a corner of the image: simulated time and, when set, the tracking error.

#include <limits>
#include <utility>
#include <string>
#include <vector>

#include "render/overlay.h"

namespace biomorph {

// "t = 1.234 s" or "t = 1.234 s   tracking error 0.096 mm, 0.36 deg" (position error in metres,
// orientation error in radians, printed in mm and degrees; the error part is omitted when the
// position error is NaN, the orientation part when it is NaN).
std::string FormatStatusLine(double time, double position_error,
                             double orientation_error = std::numeric_limits<double>::quiet_NaN());

class StatusTextOverlay : public Overlay {
 public:
  explicit StatusTextOverlay(int gridpos = mjGRID_TOPLEFT) : gridpos_(gridpos) {}

  // Set before each Render (metres, radians); NaN hides the error part.
  void set_tracking_error(double position, double orientation = std::numeric_limits<double>::quiet_NaN()) {
    position_error_ = position;
    orientation_error_ = orientation;
  }
  // An extra line under the status line (empty: none).
  void set_extra(std::string text) { extra_ = std::move(text); }

  void AddText(const mjModel* m, const mjData* d, std::vector<OverlayText>* out) override;

 private:
  int gridpos_;
  double position_error_ = std::numeric_limits<double>::quiet_NaN();
  double orientation_error_ = std::numeric_limits<double>::quiet_NaN();
  std::string extra_;
};

}  // namespace biomorph
