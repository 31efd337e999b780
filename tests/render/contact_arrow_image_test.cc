// The contact force arrow that biomorph.contact's visualize callback adds inside mjv_updateScene,
// seen in the rendered picture: models/sphere_plane.xml, a 30 g ball resting on the floor through
// one biomorph contact (MuJoCo's own ball-floor contact is excluded, so MuJoCo draws no arrow of
// its own). At rest the force on the ball is its weight, straight up, so the arrow runs from the
// bottom of the ball to m g * vis.map.force / stat.meanmass above it (MuJoCo's documented scale).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <stdexcept>
#include <string>

#include "plugin/mujoco/bound_color.h"
#include "plugin/mujoco/register.h"
#include "render/offscreen_renderer.h"
#include "tests/render/test_scene.h"

namespace biomorph {
namespace {

using test::At;
using test::Pixel;

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error("cannot read " + path);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// models/sphere_plane.xml after 0.3 s at rest; `extra_config` (<config .../> elements) is added to
// its contact instance.
struct RestingBall {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  explicit RestingBall(const std::string& extra_config = "") {
    const std::string path = std::string(BIOMORPH_MODEL_DIR) + "/sphere_plane.xml";
    std::string xml = ReadFile(path);
    const size_t end = xml.find("</instance>");
    if (end == std::string::npos) throw std::runtime_error(path + " has no plugin instance");
    xml.insert(end, extra_config);
    char err[1000] = "";
    mjSpec* spec = mj_parseXMLString(xml.c_str(), nullptr, err, sizeof err);
    if (spec == nullptr) throw std::runtime_error("cannot parse " + path + ": " + err);
    m = mj_compile(spec, nullptr);
    const std::string compile_error = m == nullptr ? mjs_getError(spec) : "";
    mj_deleteSpec(spec);
    if (m == nullptr) throw std::runtime_error("cannot compile " + path + ": " + compile_error);
    // A longer arrow than the default scale gives (0.05 m, mostly inside the 4 cm ball) and a wider
    // one, so that it stands well clear of the ball in a 320x240 picture.
    m->vis.map.force = 0.02f;
    m->vis.scale.forcewidth = 0.2f;
    d = mj_makeData(m);
    // 0.3 s: the contact's vertical oscillation (about 92 Hz, decaying at 33 /s) has died out.
    while (d->time < 0.3) mj_step(m, d);
  }
  ~RestingBall() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  RestingBall(const RestingBall&) = delete;
  RestingBall& operator=(const RestingBall&) = delete;

  int ball() const { return mj_name2id(m, mjOBJ_BODY, "ball"); }
  double radius() const { return m->geom_size[3 * mj_name2id(m, mjOBJ_GEOM, "ball")]; }
  double weight() const { return m->body_mass[ball()] * std::abs(m->opt.gravity[2]); }
  // The expected arrow: from the contact point under the ball, up by the weight times the scale.
  double length() const { return weight() * m->vis.map.force / m->stat.meanmass; }
  std::array<double, 3> base() const {
    const double* c = d->xpos + 3 * ball();
    return {c[0], c[1], c[2] - radius()};
  }
};

// A pixel of the arrow's colour: lit, and in the proportions of `rgba` (each channel divided by the
// largest, within 0.3 of rgba's). The ball and the floor are grey, the background black.
bool ArrowColoured(Pixel p, const Rgba& rgba) {
  const double top = std::max({p.r, p.g, p.b});
  const double rgba_top = std::max({rgba[0], rgba[1], rgba[2]});
  if (top < 60 || !(rgba_top > 0)) return false;
  const double got[3] = {p.r / top, p.g / top, p.b / top};
  for (int c = 0; c < 3; ++c) {
    if (std::abs(got[c] - rgba[c] / rgba_top) > 0.3) return false;
  }
  return true;
}

// The resting ball seen from the side (looking along +y, 10 degrees down), framed on the expected
// arrow, with the pixel queries the tests make.
struct SideView {
  const RestingBall& s;
  std::array<double, 3> base, lookat;
  double length, distance;
  const double azimuth = 90, elevation = -10;
  std::unique_ptr<OffscreenRenderer> renderer;

  explicit SideView(const RestingBall& ball) : s(ball), base(ball.base()), length(ball.length()) {
    lookat = {base[0], base[1], base[2] + 0.5 * length};
    distance = 1.8 * length;
    RenderOptions o;
    o.width = 320;
    o.height = 240;
    o.camera.lookat = lookat;
    o.camera.distance = distance;
    o.camera.azimuth = azimuth;
    o.camera.elevation = elevation;
    renderer = std::make_unique<OffscreenRenderer>(s.m, o);
  }
  void Render(bool contact_forces) {
    renderer->vis_options().flags[mjVIS_CONTACTFORCE] = contact_forces ? 1 : 0;
    renderer->Render(s.m, s.d);
  }
  // Image position of the point `z` above the arrow's base, `dx` to the side (world x).
  std::array<double, 2> Project(double z, double dx = 0) const {
    const double p[3] = {base[0] + dx, base[1], base[2] + z};
    return test::ProjectFree(s.m, lookat.data(), distance, azimuth, elevation, p, renderer->width(),
                             renderer->height());
  }
  Pixel At(int row, int col) const { return test::At(renderer->rgb(), renderer->width(), row, col); }
  bool ColouredAt(double z, const Rgba& rgba, double dx = 0) const {
    const auto uv = Project(z, dx);
    return ArrowColoured(At(static_cast<int>(uv[1]), static_cast<int>(uv[0])), rgba);
  }
  int CountColoured(const Rgba& rgba) const {
    int n = 0;
    for (int row = 0; row < renderer->height(); ++row) {
      for (int col = 0; col < renderer->width(); ++col) n += ArrowColoured(At(row, col), rgba) ? 1 : 0;
    }
    return n;
  }
};

TEST(ContactArrow, ThePluginsForceArrowIsInThePictureAndFollowsTheVisualisationFlag) {
  ASSERT_TRUE(PluginsRegistered()) << "libbiomorph_plugin is linked but biomorph.contact is not registered";
  RestingBall s;
  ASSERT_EQ(s.d->ncon, 0) << "MuJoCo's own ball-floor contact must be excluded in sphere_plane.xml";
  ASSERT_NEAR(s.d->xpos[3 * s.ball() + 2], s.radius(), 1e-3) << "the ball is not resting on the floor";
  ASSERT_GT(s.length(), 3 * s.radius()) << "the arrow must reach well above the ball";
  // The default bounds (fmin 0, fmax infinite) and the margin scale of 1 N: orange for 0.29 N.
  const Rgba colour = MarginColor(ContactForceMargin({0, 0, s.weight()}, {0, 0, 1}, 0.0, HUGE_VAL, 1.0));

  SideView v(s);
  // MuJoCo's default options leave contact forces off: no arrow.
  ASSERT_FALSE(v.renderer->vis_options().flags[mjVIS_CONTACTFORCE]);
  v.Render(false);
  EXPECT_EQ(v.CountColoured(colour), 0);

  v.Render(true);
  EXPECT_GT(v.CountColoured(colour), 100);
  // Along the arrow, from just above the ball to near the tip (shaft, then head): its colour.
  for (double f = 0.25; f <= 0.95; f += 0.05) {
    EXPECT_TRUE(v.ColouredAt(f * s.length(), colour)) << "at " << f << " of the arrow's length";
  }
  // Upright: beside the shaft (3 shaft radii to either side), no arrow.
  const double shaft_radius = s.m->vis.scale.forcewidth * s.m->stat.meansize;
  for (double f : {0.3, 0.5}) {
    EXPECT_FALSE(v.ColouredAt(f * s.length(), colour, 3 * shaft_radius)) << f;
    EXPECT_FALSE(v.ColouredAt(f * s.length(), colour, -3 * shaft_radius)) << f;
  }
  // The tip: the topmost pixel of the column that is not the black background is at the
  // projection of base + length z (the last pixels of the cone are narrower than a pixel and only
  // partly covered, so they are faint).
  const auto tip = v.Project(s.length()), mid = v.Project(0.5 * s.length());
  const int col = static_cast<int>(mid[0]);
  int top_row = -1;
  for (int row = static_cast<int>(mid[1]); row >= 0; --row) {
    const Pixel p = v.At(row, col);
    if (p.r + p.g + p.b > 24) top_row = row;
  }
  EXPECT_LT(v.At(0, col).r, 8) << "the picture's top is the black background";
  const double pixels_per_metre = std::abs(v.Project(0)[1] - tip[1]) / s.length();
  EXPECT_NEAR(top_row, tip[1], 2.0) << "tip " << (tip[1] - top_row) / pixels_per_metre * 1e3 << " mm off";

  // And off again.
  v.Render(false);
  EXPECT_EQ(v.CountColoured(colour), 0);
  EXPECT_FALSE(v.ColouredAt(0.5 * s.length(), colour));
}

// The arrow's colour follows the contact's force bounds (fmin, fmax in the instance's config):
// green with the weight in the middle of [0, 2 m g], red just under fmax = 1.02 m g, magenta when
// fmax = 0.8 m g is exceeded.
TEST(ContactArrow, TheArrowsColourFollowsTheContactsForceBounds) {
  const double weight = RestingBall().weight();
  struct Case {
    double fmax_over_weight;
    Rgba expected;
    const char* name;
  };
  for (const Case& c : {Case{2.0, {0, 1, 0, 1}, "green"}, Case{1.02, {1, 0.08f, 0, 1}, "red"},
                        Case{0.8, {1, 0, 1, 1}, "magenta"}}) {
    char config[128];
    std::snprintf(config, sizeof config, "<config key=\"fmin\" value=\"0\"/><config key=\"fmax\" value=\"%.6g\"/>",
                  c.fmax_over_weight * weight);
    RestingBall s(config);
    SideView v(s);
    v.Render(true);
    for (double f : {0.3, 0.5, 0.7}) {
      const auto uv = v.Project(f * s.length());
      const Pixel p = v.At(static_cast<int>(uv[1]), static_cast<int>(uv[0]));
      EXPECT_TRUE(ArrowColoured(p, c.expected)) << c.name << " at " << f << ": " << p.r << " " << p.g << " " << p.b;
    }
  }
}

}  // namespace
}  // namespace biomorph
