#include "render/force_legend_overlay.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "plugin/mujoco/bound_color.h"
#include "plugin/mujoco/visualize.h"

namespace biomorph {

namespace {

constexpr float kBackground[3] = {0.12f, 0.12f, 0.12f};
constexpr float kText[3] = {0.95f, 0.95f, 0.95f};
constexpr int kRampSteps = 48;

int TextWidth(const mjrContext* con, const char* text) {
  int w = 0;
  for (const char* c = text; *c; ++c) w += con->charWidth[static_cast<unsigned char>(*c)];
  return w;
}

// Text centred in rect, on the legend's background.
void Label(const mjrContext* con, const mjrRect& rect, const char* text) {
  mjr_label(rect, mjFONT_NORMAL, text, kBackground[0], kBackground[1], kBackground[2], 1.0f, kText[0], kText[1],
            kText[2], con);
}

// A label of its text's width (plus `pad` each side), centred at x, bottom at y.
void LabelAt(const mjrContext* con, int x, int y, int pad, const char* text) {
  const int w = TextWidth(con, text) + 2 * pad;
  Label(con, {x - w / 2, y, w, con->charHeight}, text);
}

void Rectangle(const mjrRect& rect, const Rgba& c) { mjr_rectangle(rect, c[0], c[1], c[2], 1.0f); }

}  // namespace

double PixelsPerMetre(const mjvGLCamera& camera, const double p_W[3], int height) {
  const double visible_at_near = camera.frustum_top - camera.frustum_bottom;  // view height at the near plane
  if (!(visible_at_near > 0) || height <= 0) return 0.0;
  if (camera.orthographic) return height / visible_at_near;
  double depth = 0;
  for (int i = 0; i < 3; ++i) depth += (p_W[i] - camera.pos[i]) * camera.forward[i];
  if (!(depth > 0) || !(camera.frustum_near > 0)) return 0.0;
  return height / (visible_at_near * depth / camera.frustum_near);
}

double LegendForce(double pixels_per_newton, double max_pixels) {
  if (!(pixels_per_newton > 0) || !(max_pixels > 0) || !std::isfinite(pixels_per_newton) ||
      !std::isfinite(max_pixels)) {
    return 0.0;
  }
  const double limit = max_pixels / pixels_per_newton;  // N
  const double decade = std::pow(10.0, std::floor(std::log10(limit)));
  for (const double mantissa : {5.0, 2.0, 1.0}) {
    // A relative tolerance absorbs the rounding of log10 and pow at exact round values.
    if (mantissa * decade <= limit * (1 + 1e-12)) return mantissa * decade;
  }
  return decade;  // not reached: decade <= limit
}

void ForceLegendOverlay::Draw2D(const mjModel* m, const mjvScene& scn, const mjrRect& viewport,
                                const mjrContext* con) {
  box_ = bar_ = {0, 0, 0, 0};
  force_ = 0;
  const int ch = con->charHeight, pad = std::max(2, ch / 4);
  const int ramp_width = std::max(40, std::min(viewport.width / 6, 8 * ch));
  // Row texts: "force 1.88 mm/N" [bar] "20 N"; "margin" [violated][ramp] "2 N"; ticks under the ramp.
  char force_title[64] = "", force_value[32] = "", ramp_end[32];
  if (force_bar_) {
    const mjvGLCamera camera = mjv_averageCamera(scn.camera, scn.camera + 1);
    const double per_newton = ForceArrowScale(m) * PixelsPerMetre(camera, m->stat.center, viewport.height);
    force_ = LegendForce(per_newton, ramp_width);
    bar_.width = static_cast<int>(std::lround(force_ * per_newton));
    std::snprintf(force_title, sizeof force_title, "force %.3g mm/N", 1e3 * ForceArrowScale(m));
    std::snprintf(force_value, sizeof force_value, "%g N", force_);
  }
  const bool bar_row = force_ > 0, ramp_rows = colour_map_;
  if (!bar_row && !ramp_rows) return;
  const char* kMarginTitle = "margin";
  std::snprintf(ramp_end, sizeof ramp_end, "%g N", kMarginColorScale);
  const int title_width = std::max(bar_row ? TextWidth(con, force_title) : 0,
                                   ramp_rows ? TextWidth(con, kMarginTitle) : 0) + 2 * pad;
  const int swatch = ramp_rows ? 2 * ch : 0;  // the "violated" swatch left of the ramp
  const int end_width = std::max(bar_row ? TextWidth(con, force_value) : 0,
                                 ramp_rows ? TextWidth(con, ramp_end) : 0) + 2 * pad;
  const int width = title_width + swatch + 2 * pad + ramp_width + end_width + pad;
  const int row = ch + pad;
  const int height = (bar_row ? row : 0) + (ramp_rows ? 2 * row : 0) + pad;
  box_ = {viewport.left + viewport.width - width - pad, viewport.bottom + pad, width, height};
  mjr_rectangle(box_, kBackground[0], kBackground[1], kBackground[2], 1.0f);
  const int x_title = box_.left, x_ramp = x_title + title_width + swatch + pad, x_end = x_ramp + ramp_width;
  int y = box_.bottom + box_.height - row;  // rows from the top
  if (bar_row) {
    Label(con, {x_title, y, title_width, ch}, force_title);
    const int thickness = std::max(3, ch / 4);
    bar_ = {x_ramp, y + (ch - thickness) / 2, bar_.width, thickness};
    Rectangle(bar_, {kText[0], kText[1], kText[2], 1.0f});
    Label(con, {x_end, y, end_width, ch}, force_value);
    y -= row;
  }
  if (ramp_rows) {
    Label(con, {x_title, y, title_width, ch}, kMarginTitle);
    Rectangle({x_ramp - pad - swatch, y, swatch, ch}, MarginColor(-1.0));
    for (int k = 0; k < kRampSteps; ++k) {
      const int x0 = x_ramp + k * ramp_width / kRampSteps, x1 = x_ramp + (k + 1) * ramp_width / kRampSteps;
      Rectangle({x0, y, x1 - x0, ch}, MarginColor((k + 0.5) / kRampSteps * kMarginColorScale));
    }
    Label(con, {x_end, y, end_width, ch}, ramp_end);
    y -= row;
    LabelAt(con, x_ramp - pad - swatch / 2, y, pad, "< 0");
    char text[32];
    for (const double f : {0.0, 0.5}) {
      std::snprintf(text, sizeof text, "%g", f * kMarginColorScale);
      LabelAt(con, x_ramp + static_cast<int>(f * ramp_width), y, pad, text);
    }
  }
}

}  // namespace biomorph
