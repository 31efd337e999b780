// The contact force arrow that biomorph.contact's visualize callback adds inside mjv_updateScene,
// seen in the rendered picture: models/sphere_plane.xml, a 30 g ball resting on the floor through
// one biomorph contact (MuJoCo's own ball-floor contact is excluded, so MuJoCo draws no arrow of
// its own). At rest the force on the ball is its weight, straight up, so the arrow runs from the
// bottom of the ball to m g * vis.map.force / stat.meanmass above it (MuJoCo's documented scale,
// ForceArrowScale, set by SetForceArrowScale as `biomorph simulate --force-scale` does). Also the
// legend of the arrows and the colours (ForceLegendOverlay) in the same picture.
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
#include "plugin/mujoco/visualize.h"
#include "render/force_legend_overlay.h"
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
// its contact instance, and the ball is pushed down by `push` newtons besides its weight.
struct RestingBall {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  double push = 0;
  explicit RestingBall(const std::string& extra_config = "", double push_newtons = 0.0) : push(push_newtons) {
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
    d->xfrc_applied[6 * ball() + 2] = -push;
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
  double load() const { return weight() + push; }  // N: the contact force at rest
  // The expected arrow: from the contact point under the ball, up by the load times the scale.
  double length() const { return load() * ForceArrowScale(m); }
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

  explicit SideView(const RestingBall& ball, int width = 320, int height = 240)
      : s(ball), base(ball.base()), length(ball.length()) {
    lookat = {base[0], base[1], base[2] + 0.5 * length};
    distance = 1.8 * length;
    RenderOptions o;
    o.width = width;
    o.height = height;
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

// The tip: the topmost pixel of the arrow's column that is not the black background is at the
// projection of base + length z (the last pixels of the cone are narrower than a pixel and only
// partly covered, so they are faint).
void ExpectTipAtTheProjection(const SideView& v) {
  const auto tip = v.Project(v.length), mid = v.Project(0.5 * v.length);
  const int col = static_cast<int>(mid[0]);
  int top_row = -1;
  for (int row = static_cast<int>(mid[1]); row >= 0; --row) {
    const Pixel p = v.At(row, col);
    if (p.r + p.g + p.b > 12) top_row = row;
  }
  EXPECT_LT(v.At(0, col).r, 8) << "the picture's top is the black background";
  const double pixels_per_metre = std::abs(v.Project(0)[1] - tip[1]) / v.length;
  EXPECT_NEAR(top_row, tip[1], 2.0) << "tip " << (tip[1] - top_row) / pixels_per_metre * 1e3 << " mm off";
}

TEST(ContactArrow, ThePluginsForceArrowIsInThePictureAndFollowsTheVisualisationFlag) {
  ASSERT_TRUE(PluginsRegistered()) << "libbiomorph_plugin is linked but biomorph.contact is not registered";
  RestingBall s;
  ASSERT_EQ(s.d->ncon, 0) << "MuJoCo's own ball-floor contact must be excluded in sphere_plane.xml";
  ASSERT_NEAR(s.d->xpos[3 * s.ball() + 2], s.radius(), 1e-3) << "the ball is not resting on the floor";
  ASSERT_GT(s.length(), 3 * s.radius()) << "the arrow must reach well above the ball";
  // The default bounds (fmin 0, fmax infinite, friction 1): a margin of the weight, 0.29 N, red-orange.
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
  ExpectTipAtTheProjection(v);

  // And off again.
  v.Render(false);
  EXPECT_EQ(v.CountColoured(colour), 0);
  EXPECT_FALSE(v.ColouredAt(0.5 * s.length(), colour));
}

// The arrow's colour follows the contact's margin in newtons to its force bounds (fmin, fmax in
// the instance's config), for the ball pushed down to a load of 6 N: green with 6 N to spare under
// fmax = 2 load, red with 0.12 N under fmax = 1.02 load, magenta when fmax = 0.8 load is exceeded.
TEST(ContactArrow, TheArrowsColourFollowsTheContactsForceMarginInNewtons) {
  const double push = 6.0 - RestingBall().weight(), load = 6.0;
  ASSERT_GT(load, 2 * kMarginColorScale);
  struct Case {
    double fmax_over_weight;
    Rgba expected;
    const char* name;
  };
  for (const Case& c : {Case{2.0, {0, 1, 0, 1}, "green"}, Case{1.02, {1, 0.08f, 0, 1}, "red"},
                        Case{0.8, {1, 0, 1, 1}, "magenta"}}) {
    char config[128];
    std::snprintf(config, sizeof config, "<config key=\"fmin\" value=\"0\"/><config key=\"fmax\" value=\"%.6g\"/>",
                  c.fmax_over_weight * load);
    RestingBall s(config, push);
    ASSERT_NEAR(s.load(), load, 1e-9);
    SetForceArrowScale(s.m, 0.15 / load);  // a 15 cm arrow, reaching well above the 4 cm ball
    SideView v(s);
    v.Render(true);
    for (double f : {0.3, 0.5, 0.7}) {
      const auto uv = v.Project(f * s.length());
      const Pixel p = v.At(static_cast<int>(uv[1]), static_cast<int>(uv[0]));
      EXPECT_TRUE(ArrowColoured(p, c.expected)) << c.name << " at " << f << ": " << p.r << " " << p.g << " " << p.b;
    }
  }
}

// --force-scale's path: SetForceArrowScale sets the model's map.force; the scene's arrow geom
// (drawn at half its size[2], scene_geoms.h) and the arrow in the picture follow the scale.
TEST(ForceArrowScale, TheArrowIsTheWeightTimesTheScaleLong) {
  RestingBall s;
  for (const double metres_per_newton : {0.3, 0.5}) {
    SCOPED_TRACE(metres_per_newton);
    SetForceArrowScale(s.m, metres_per_newton);
    EXPECT_NEAR(ForceArrowScale(s.m), metres_per_newton, 1e-6 * metres_per_newton);
    mjvOption opt;
    mjv_defaultOption(&opt);
    opt.flags[mjVIS_CONTACTFORCE] = 1;
    mjvCamera cam;
    mjv_defaultFreeCamera(s.m, &cam);
    mjvScene scn;
    mjv_defaultScene(&scn);
    mjv_makeScene(s.m, &scn, 1000);
    mjv_updateScene(s.m, s.d, &opt, nullptr, &cam, mjCAT_ALL, &scn);
    int arrows = 0;
    for (int i = 0; i < scn.ngeom; ++i) {
      const mjvGeom& g = scn.geoms[i];
      if (g.type != mjGEOM_ARROW || g.category != mjCAT_DECOR) continue;
      ++arrows;
      // the contact force at rest is the load within 1e-4 (the spring's last oscillation)
      EXPECT_NEAR(0.5 * g.size[2], s.load() * metres_per_newton, 1e-4 * s.load() * metres_per_newton);
    }
    mjv_freeScene(&scn);
    EXPECT_EQ(arrows, 1);
    SideView v(s);
    ASSERT_GT(v.length, 3 * s.radius()) << "the tip must be above the ball";
    EXPECT_NEAR(v.length, s.load() * metres_per_newton, 1e-6);
    v.Render(true);
    ExpectTipAtTheProjection(v);
  }
}

TEST(ForceArrowScale, RejectsScalesThatAreNotFinitePositiveNumbers) {
  RestingBall s;
  for (const double bad : {0.0, -0.01, std::nan(""), HUGE_VAL}) {
    EXPECT_THROW(SetForceArrowScale(s.m, bad), std::invalid_argument) << bad;
  }
  s.m->stat.meanmass = 0;
  EXPECT_THROW(SetForceArrowScale(s.m, 0.01), std::invalid_argument);
  EXPECT_EQ(ForceArrowScale(s.m), 0.0);
}

// The default of `biomorph simulate`: the model's scale, shortened so that the largest fmax spans
// at most 0.3 extent (hand3.xml: 0.01 m/N, extent 0.25 m, fmax 40 N -> 1.875 mm/N, 37 N = 69 mm).
TEST(ForceArrowScale, TheFittedScaleKeepsTheLargestBoundWithinAShareOfTheExtent) {
  RestingBall s;
  SetForceArrowScale(s.m, 0.01);
  s.m->stat.extent = 0.25;
  struct Case {
    double fmax, expected;
  };
  for (const Case& c : {Case{40, 0.001875}, Case{7.5, 0.01}, Case{1, 0.01}, Case{HUGE_VAL, 0.01}, Case{0, 0.01},
                        Case{std::nan(""), 0.01}}) {
    EXPECT_NEAR(FittedForceArrowScale(s.m, c.fmax), c.expected, 1e-8) << c.fmax;
  }
  EXPECT_NEAR(FittedForceArrowScale(s.m, 40, 0.6), 0.00375, 1e-8);
}

// ---------------------------------------------------------------------------------------------
// The legend.

TEST(ForceLegend, TheLegendForceIsTheLongestRoundForceThatFits) {
  struct Case {
    double pixels_per_newton, max_pixels, force;
  };
  for (const Case& c : {Case{7, 100, 10}, Case{2, 100, 50}, Case{4, 100, 20}, Case{10, 100, 10}, Case{0.3, 100, 200},
                        Case{1000, 100, 0.1}, Case{0.9, 100, 100}, Case{0, 100, 0}, Case{5, 0, 0},
                        Case{std::nan(""), 100, 0}}) {
    EXPECT_DOUBLE_EQ(LegendForce(c.pixels_per_newton, c.max_pixels), c.force)
        << c.pixels_per_newton << " px/N within " << c.max_pixels << " px";
  }
}

// The bar stands for an arrow at the depth of <statistic center>, across the view: with the centre
// on the arrow, the bar is as long as the legend's force times the scale in an independent pinhole
// projection there, and PixelsPerMetre agrees with that projection.
TEST(ForceLegend, TheBarIsAsLongPerNewtonAsTheArrowInThePicture) {
  RestingBall s;
  SideView v(s, 960, 720);
  for (int k = 0; k < 3; ++k) s.m->stat.center[k] = v.lookat[k];
  auto legend = std::make_shared<ForceLegendOverlay>(true, true);
  v.renderer->AddOverlay(legend);
  v.Render(true);
  // Pixels per metre across the view at the arrow's middle (world x is the image's horizontal).
  const double half = 0.05;
  const double per_metre = std::abs(v.Project(0.5 * v.length, half)[0] - v.Project(0.5 * v.length, -half)[0]) /
                           (2 * half);
  const mjvGLCamera camera = mjv_averageCamera(v.renderer->scene().camera, v.renderer->scene().camera + 1);
  EXPECT_NEAR(PixelsPerMetre(camera, s.m->stat.center, v.renderer->height()), per_metre, 0.002 * per_metre);
  // An arrow of the legend's force across the view there would be the bar's length.
  ASSERT_GT(legend->force(), 0);
  const double expected_bar = legend->force() * ForceArrowScale(s.m) * per_metre;
  EXPECT_NEAR(legend->bar().width, expected_bar, 0.5 + 0.002 * expected_bar);
  // The bar in the picture: a light row of bar().width pixels (rows of the image are top-down).
  const mjrRect bar = legend->bar();
  const int row = v.renderer->height() - 1 - (bar.bottom + bar.height / 2);
  int light = 0;
  for (int col = bar.left - 3; col < bar.left + bar.width + 3; ++col) light += v.At(row, col).g > 200 ? 1 : 0;
  EXPECT_NEAR(light, bar.width, 1);
}

// The legend changes only the pixels of its box in the bottom-right corner; the colour map is in
// it (red, yellow, green and magenta pixels), and without the force bar the box is smaller.
TEST(ForceLegend, TheLegendAppearsInItsBoxAndNowhereElse) {
  RestingBall s;
  SideView v(s, 960, 720);
  v.Render(true);
  const std::vector<uint8_t> plain = v.renderer->rgb();
  auto legend = std::make_shared<ForceLegendOverlay>(true, true);
  v.renderer->AddOverlay(legend);
  v.Render(true);
  const int W = v.renderer->width(), H = v.renderer->height();
  const mjrRect box = legend->box();
  ASSERT_GT(box.width, 0);
  EXPECT_LE(box.left + box.width, W);
  EXPECT_GT(box.left, W / 3) << "in the right part";
  int inside = 0, outside = 0, red = 0, yellow = 0, green = 0, magenta = 0;
  for (int row = 0; row < H; ++row) {
    for (int col = 0; col < W; ++col) {
      const Pixel a = test::At(plain, W, row, col), b = v.At(row, col);
      const bool diff = a.r != b.r || a.g != b.g || a.b != b.b;
      const int gl_row = H - 1 - row;
      const bool in_box = col >= box.left && col < box.left + box.width && gl_row >= box.bottom &&
                          gl_row < box.bottom + box.height;
      if (diff) (in_box ? inside : outside)++;
      if (!in_box) continue;
      red += b.r > 200 && b.g < 60 && b.b < 60;
      yellow += b.r > 200 && b.g > 200 && b.b < 60;
      green += b.g > 200 && b.r < 60 && b.b < 60;
      magenta += b.r > 200 && b.b > 200 && b.g < 60;
    }
  }
  EXPECT_GT(inside, 500);
  EXPECT_EQ(outside, 0);
  for (const int n : {red, yellow, green, magenta}) EXPECT_GT(n, 20);
  // Switched off: the plain picture again.
  legend->set_enabled(false);
  v.Render(true);
  EXPECT_EQ(v.renderer->rgb(), plain);
  // The colour map alone: lower, no bar.
  const int full_height = box.height;
  auto colours_only = std::make_shared<ForceLegendOverlay>(false, true);
  v.renderer->AddOverlay(colours_only);
  v.Render(true);
  EXPECT_LT(colours_only->box().height, full_height);
  EXPECT_EQ(colours_only->bar().width, 0);
}

}  // namespace
}  // namespace biomorph
