// Images of the known scene tests/render/scene.xml rendered with OSMesa: properties checked against
// an independent pinhole projection of the scene's objects (test_scene.h), including two facts of
// MuJoCo's renderer that the overlays rely on: decoration geoms cast no shadow (ArrowsCastNoShadow),
// and an mjGEOM_ARROW is drawn at half its size[2] (ArrowTipIsAtTheEndPoint).
#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>

#include "render/mujoco_gl_loader.h"
#include "render/offscreen_renderer.h"
#include "plugin/mujoco/scene_geoms.h"
#include "render/status_text_overlay.h"
#include "render/tendon_tension_overlay.h"
#include "tests/render/test_scene.h"

namespace biomorph {
namespace {

using test::At;
using test::Pixel;
using test::Scene;

RenderOptions FrontCamera() {
  RenderOptions o;
  o.camera.name = "front";
  return o;
}

// Pixel at the projection of world point p through camera "front".
Pixel PixelAt(const Scene& s, const OffscreenRenderer& r, const double p[3], int* row = nullptr, int* col = nullptr) {
  const auto uv = test::Project(s.m, s.d, s.Id(mjOBJ_CAMERA, "front"), p, r.width(), r.height());
  const int c = static_cast<int>(uv[0]), rr = static_cast<int>(uv[1]);
  EXPECT_GE(c, 0);
  EXPECT_LT(c, r.width());
  EXPECT_GE(rr, 0);
  EXPECT_LT(rr, r.height());
  if (row) *row = rr;
  if (col) *col = c;
  return At(r.rgb(), r.width(), rr, c);
}

std::string ExceptionText(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

TEST(OffscreenRenderer, SizeFromTheModelOrFromOptions) {
  Scene s;
  OffscreenRenderer from_model(s.m, FrontCamera());
  EXPECT_EQ(from_model.width(), s.m->vis.global.offwidth);
  EXPECT_EQ(from_model.height(), s.m->vis.global.offheight);
  EXPECT_EQ(from_model.Render(s.m, s.d).size(), size_t(3) * s.m->vis.global.offwidth * s.m->vis.global.offheight);

  RenderOptions o = FrontCamera();
  o.width = 200;
  o.height = 90;
  OffscreenRenderer sized(s.m, o);
  EXPECT_EQ(sized.Render(s.m, s.d).size(), size_t(3) * 200 * 90);
  // The sphere is still where the projection with the new aspect ratio puts it.
  EXPECT_TRUE(test::RedDominant(PixelAt(s, sized, s.d->geom_xpos + 3 * s.Id(mjOBJ_GEOM, "ball"))));
}

TEST(OffscreenRenderer, KnownSceneSphereIsRedAtItsProjectionCornersAreNot) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  const auto& rgb = r.Render(s.m, s.d);
  std::set<int> colours;
  for (size_t i = 0; i < rgb.size(); i += 3) colours.insert(rgb[i] << 16 | rgb[i + 1] << 8 | rgb[i + 2]);
  EXPECT_GT(colours.size(), 20u) << "image is (nearly) a single colour";

  int row, col;
  PixelAt(s, r, s.d->geom_xpos + 3 * s.Id(mjOBJ_GEOM, "ball"), &row, &col);
  // The sphere's radius projects to about 0.1 / 1.2 / tan(22.5 deg) * H/2 ~ 24 px; check a 9x9 patch.
  for (int dr = -4; dr <= 4; ++dr) {
    for (int dc = -4; dc <= 4; ++dc) {
      const Pixel p = At(rgb, r.width(), row + dr, col + dc);
      EXPECT_TRUE(test::RedDominant(p)) << "at " << row + dr << "," << col + dc << ": " << p.r << " " << p.g << " " << p.b;
    }
  }
  const int W = r.width(), H = r.height();
  for (const auto& rc : {std::pair{0, 0}, {0, W - 1}, {H - 1, 0}, {H - 1, W - 1}}) {
    const Pixel p = At(rgb, W, rc.first, rc.second);
    EXPECT_FALSE(test::RedDominant(p)) << "corner " << rc.first << "," << rc.second;
  }
  // Bottom rows see the grey plane: r, g, b nearly equal and not black.
  const Pixel floor = At(rgb, W, H - 2, W / 2);
  EXPECT_GT(floor.r, 40);
  EXPECT_NEAR(floor.r, floor.g, 8);
  EXPECT_NEAR(floor.g, floor.b, 8);
}

TEST(OffscreenRenderer, TwoRendersOfTheSameStateAreIdentical) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  const std::vector<uint8_t> first = r.Render(s.m, s.d);
  const std::vector<uint8_t> second = r.Render(s.m, s.d);
  EXPECT_TRUE(first == second);
  OffscreenRenderer other(s.m, FrontCamera());  // a second context in the same process
  EXPECT_TRUE(other.Render(s.m, s.d) == first);
  // and a different state gives a different image
  s.d->qpos[0] += 0.05;
  mj_forward(s.m, s.d);
  EXPECT_FALSE(r.Render(s.m, s.d) == first);
}

TEST(OffscreenRenderer, RowsAreTopDown) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  r.Render(s.m, s.d);
  int row, col;
  const Pixel marker = PixelAt(s, r, s.d->geom_xpos + 3 * s.Id(mjOBJ_GEOM, "marker"), &row, &col);
  ASSERT_LT(row, r.height() / 3) << "the marker box must project into the upper part of the view";
  EXPECT_TRUE(test::BlueDominant(marker)) << marker.r << " " << marker.g << " " << marker.b;
  // In a bottom-up (unflipped) image the marker would be at the mirrored row.
  const Pixel mirrored = At(r.rgb(), r.width(), r.height() - 1 - row, col);
  EXPECT_FALSE(test::BlueDominant(mirrored));
}

TEST(OffscreenRenderer, ShadowsCanBeSwitchedOff) {
  Scene s;
  // The directional light (dir 0 0.5 -1) casts the sphere's shadow around (0, 0.125, 0).
  const double* ball = s.d->geom_xpos + 3 * s.Id(mjOBJ_GEOM, "ball");
  const double shadow[3] = {ball[0], ball[1] + 0.5 * ball[2], 0};
  OffscreenRenderer with(s.m, FrontCamera());
  with.Render(s.m, s.d);
  RenderOptions o = FrontCamera();
  o.shadows = false;
  OffscreenRenderer without(s.m, o);
  without.Render(s.m, s.d);
  const Pixel dark = PixelAt(s, with, shadow), lit = PixelAt(s, without, shadow);
  EXPECT_LT(dark.g + 30, lit.g) << dark.g << " vs " << lit.g;
  // away from the shadow the floor is the same
  const Pixel a = At(with.rgb(), with.width(), with.height() - 2, 4), b = At(without.rgb(), without.width(), without.height() - 2, 4);
  EXPECT_NEAR(a.g, b.g, 2);
}

TEST(OffscreenRenderer, UnknownCameraErrorNamesItAndListsTheCameras) {
  Scene s;
  RenderOptions o;
  o.camera.name = "no_such_camera";
  const std::string text = ExceptionText([&] { OffscreenRenderer r(s.m, o); });
  EXPECT_NE(text.find("no_such_camera"), std::string::npos) << text;
  EXPECT_NE(text.find("front"), std::string::npos) << text;
  EXPECT_NE(text.find("top"), std::string::npos) << text;
  EXPECT_THROW(MakeCamera(s.m, o.camera), std::invalid_argument);
}

TEST(OffscreenRenderer, FreeCameraLooksAtItsLookatPoint) {
  Scene s;
  const double* ball = s.d->geom_xpos + 3 * s.Id(mjOBJ_GEOM, "ball");
  std::vector<uint8_t> images[2];
  const double azimuths[2] = {90, 30};
  for (int i = 0; i < 2; ++i) {
    RenderOptions o;
    o.camera.lookat = std::array<double, 3>{ball[0], ball[1], ball[2]};
    o.camera.distance = 1.0;
    o.camera.azimuth = azimuths[i];
    o.camera.elevation = -15;
    OffscreenRenderer r(s.m, o);
    images[i] = r.Render(s.m, s.d);
    const Pixel centre = At(images[i], r.width(), r.height() / 2, r.width() / 2);
    EXPECT_TRUE(test::RedDominant(centre)) << "azimuth " << azimuths[i];
  }
  EXPECT_FALSE(images[0] == images[1]);
}

TEST(OffscreenRenderer, BadCameraParametersAreRejected) {
  Scene s;
  CameraSpec bad_distance;
  bad_distance.distance = -1;
  EXPECT_NE(ExceptionText([&] { MakeCamera(s.m, bad_distance); }).find("distance"), std::string::npos);
  CameraSpec both;
  both.name = "front";
  both.azimuth = 10;
  EXPECT_NE(ExceptionText([&] { MakeCamera(s.m, both); }).find("front"), std::string::npos);
  CameraSpec nan_lookat;
  nan_lookat.lookat = std::array<double, 3>{0, std::nan(""), 0};
  EXPECT_NE(ExceptionText([&] { MakeCamera(s.m, nan_lookat); }).find("lookat"), std::string::npos);
  EXPECT_EQ(CameraNames(s.m), (std::vector<std::string>{"front", "top"}));
}

TEST(OffscreenRenderer, InvalidSizeIsAClearError) {
  Scene s;
  RenderOptions huge = FrontCamera();
  huge.width = 1 << 20;
  huge.height = 8;
  EXPECT_NE(ExceptionText([&] { OffscreenRenderer r(s.m, huge); }).find("1048576"), std::string::npos);
  RenderOptions negative = FrontCamera();
  negative.width = -5;
  EXPECT_THROW(OffscreenRenderer(s.m, negative), std::invalid_argument);
}

TEST(OffscreenRenderer, RejectsAModelOfDifferentStructure) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  mjModel* copy = mj_copyModel(nullptr, s.m);
  copy->ngeom -= 1;  // pretend a different structure (only the counts are compared)
  EXPECT_THROW(r.Render(copy, s.d), std::invalid_argument);
  copy->ngeom += 1;
  mj_deleteModel(copy);
}

// In this process (not only in the link lines, which check_gl_linkage.cmake reads): no EGL, GLX
// or libGL is loaded, OSMesa is, and MuJoCo's renderer is the classic OpenGL one.
TEST(OffscreenRenderer, LinksNoGlxOrEgl) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  r.Render(s.m, s.d);
  std::ifstream maps("/proc/self/maps");
  std::string line;
  bool osmesa = false;
  while (std::getline(maps, line)) {
    EXPECT_EQ(line.find("libGLX"), std::string::npos) << line;
    EXPECT_EQ(line.find("libEGL"), std::string::npos) << line;
    EXPECT_EQ(line.find("libGL.so"), std::string::npos) << line;
    EXPECT_EQ(line.find("libOpenGL"), std::string::npos) << line;
    osmesa = osmesa || line.find("libOSMesa") != std::string::npos;
  }
  EXPECT_TRUE(osmesa);
  EXPECT_EQ(PredictMujocoGlPlatform(), GlPlatform::kOsMesa);
  mjrRendererInfo info;
  mjr_defaultRendererInfo(&info);
  mjr_getRendererInfo(&info);
  ASSERT_NE(info.renderer, nullptr);
  EXPECT_STREQ(info.renderer, "classic");
}

TEST(Overlays, SceneHookArrowCoversTheSphereAndCanBeSwitchedOff) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  const double* ball = s.d->geom_xpos + 3 * s.Id(mjOBJ_GEOM, "ball");
  // A wide green arrow across the front of the sphere (between it and the camera).
  const Point3 from = {ball[0] - 0.3, ball[1] - 0.3, ball[2]}, to = {ball[0] + 0.3, ball[1] - 0.3, ball[2]};
  int added = 0;
  auto hook = MakeSceneHook([&](mjvScene* scn) { added += AddArrow(scn, from, to, 0.05, {0, 1, 0, 1}); });
  r.AddOverlay(hook);
  const double centre[3] = {ball[0], ball[1] - 0.3, ball[2]};
  r.Render(s.m, s.d);
  EXPECT_EQ(added, 1);
  EXPECT_TRUE(test::GreenDominant(PixelAt(s, r, centre)));
  hook->set_enabled(false);
  r.Render(s.m, s.d);
  EXPECT_EQ(added, 1);
  EXPECT_TRUE(test::RedDominant(PixelAt(s, r, centre)));
}

// The drawn arrow starts at `from` and ends at `to`: MuJoCo draws an mjGEOM_ARROW at half its
// size[2], which AddArrow compensates. Scanned along the arrow's image row against the background.
TEST(Overlays, ArrowTipIsAtTheEndPoint) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  // A horizontal arrow in front of the black background (z = 0.45, between sphere and marker).
  const Point3 from = {-0.3, -0.3, 0.45}, to = {0.2, -0.3, 0.45};
  r.AddOverlay(MakeSceneHook([&](mjvScene* scn) { AddArrow(scn, from, to, 0.02, {0, 1, 0, 1}); }));
  r.Render(s.m, s.d);
  const int cam = s.Id(mjOBJ_CAMERA, "front");
  const auto a = test::Project(s.m, s.d, cam, from.data(), r.width(), r.height());
  const auto b = test::Project(s.m, s.d, cam, to.data(), r.width(), r.height());
  const int row = static_cast<int>(a[1]);
  ASSERT_EQ(row, static_cast<int>(b[1]));
  int first = -1, last = -1;
  for (int c = 0; c < r.width(); ++c) {
    if (!test::GreenDominant(At(r.rgb(), r.width(), row, c))) continue;
    if (first < 0) first = c;
    last = c;
  }
  // One pixel is 1 / 322 m here (0.9 m from the camera, fovy 45, 240 rows).
  EXPECT_NEAR(first, a[0], 2.5) << "the arrow's tail";
  EXPECT_NEAR(last, b[0], 2.5) << "the arrow's tip (an uncompensated arrow ends half-way, at column "
                               << 0.5 * (a[0] + b[0]) << ")";
  // The shaft is continuous in between.
  for (int c = first; c <= last; ++c) EXPECT_TRUE(test::GreenDominant(At(r.rgb(), r.width(), row, c))) << c;
}

// MuJoCo's renderer leaves decorations (mjCAT_DECOR, as AddArrow makes) out of the shadow map: an
// arrow above the floor casts no shadow. The sphere, a model geom, does.
TEST(Overlays, ArrowsCastNoShadow) {
  Scene s;
  OffscreenRenderer plain(s.m, FrontCamera()), with_arrow(s.m, FrontCamera());
  // A wide arrow 8 cm above the floor; the light's direction (0, 0.5, -1) puts its shadow 4 cm behind it.
  const Point3 from = {-0.35, -0.5, 0.08}, to = {-0.05, -0.5, 0.08};
  with_arrow.AddOverlay(MakeSceneHook([&](mjvScene* scn) { AddArrow(scn, from, to, 0.02, {0, 1, 0, 1}); }));
  plain.Render(s.m, s.d);
  with_arrow.Render(s.m, s.d);
  const double arrow[3] = {-0.2, -0.5, 0.08}, shadow[3] = {-0.2, -0.46, 0};
  EXPECT_TRUE(test::GreenDominant(PixelAt(s, with_arrow, arrow)));
  const Pixel lit = PixelAt(s, plain, shadow), under = PixelAt(s, with_arrow, shadow);
  EXPECT_GT(lit.g, 40);
  EXPECT_NEAR(under.g, lit.g, 3) << "the floor where the arrow's shadow would fall";
}

TEST(Overlays, AddArrowRespectsSceneCapacityAndRejectsDegenerateArrows) {
  mjvScene scn;
  mjv_defaultScene(&scn);
  mjv_makeScene(nullptr, &scn, 1);
  const Rgba c = {1, 0, 0, 1};
  EXPECT_FALSE(AddArrow(&scn, {0, 0, 0}, {0, 0, 0}, 0.01, c));  // zero length
  EXPECT_FALSE(AddArrow(&scn, {0, 0, 0}, {0, 0, std::nan("")}, 0.01, c));
  EXPECT_FALSE(AddArrow(&scn, {0, 0, 0}, {0, 0, 1}, 0, c));
  EXPECT_EQ(scn.ngeom, 0);
  EXPECT_TRUE(AddForceArrow(&scn, {1, 2, 3}, {0, 0, 10}, 0.01, 0.01, c));
  EXPECT_EQ(scn.ngeom, 1);
  // The arrow starts at the point; it is length_per_newton * |f| = 0.1 long, which MuJoCo's renderer
  // draws from size[2] = 0.2 (the image test ArrowTipIsAtTheEndPoint checks the drawn length).
  // It points along the force: the geom's z axis (third column of mat) is +z.
  EXPECT_NEAR(scn.geoms[0].pos[0], 1, 1e-6);
  EXPECT_NEAR(scn.geoms[0].pos[2], 3, 1e-6);
  EXPECT_NEAR(scn.geoms[0].size[2], 0.2, 1e-6);
  EXPECT_NEAR(scn.geoms[0].mat[8], 1, 1e-6);
  EXPECT_EQ(scn.geoms[0].category, mjCAT_DECOR);
  EXPECT_FALSE(AddArrow(&scn, {0, 0, 0}, {0, 0, 1}, 0.01, c));  // full
  EXPECT_EQ(scn.ngeom, 1);
  mjv_freeScene(&scn);
}

TEST(Overlays, TendonColouredByTension) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  const int cord = s.Id(mjOBJ_TENDON, "cord");
  const double* a = s.d->site_xpos + 3 * s.Id(mjOBJ_SITE, "anchor_low");
  const double* b = s.d->site_xpos + 3 * s.Id(mjOBJ_SITE, "anchor_high");
  const double mid[3] = {0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])};
  r.Render(s.m, s.d);
  EXPECT_TRUE(test::GreenDominant(PixelAt(s, r, mid)));  // the model's own colour
  EXPECT_GE(RecolorTendon(&r.scene(), cord, {1, 0, 0, 1}), 1);
  EXPECT_EQ(RecolorTendon(&r.scene(), cord + 1, {1, 0, 0, 1}), 0);

  auto tensions = std::make_shared<TendonTensionOverlay>();  // margins in N (bound_color.h)
  r.AddOverlay(tensions);
  tensions->tensions().push_back({cord, 0.0, 0.0, 10.0});  // at tmin: red
  r.Render(s.m, s.d);
  const Pixel at_bound = PixelAt(s, r, mid);
  EXPECT_TRUE(test::RedDominant(at_bound)) << at_bound.r << " " << at_bound.g << " " << at_bound.b;
  tensions->tensions()[0].tension = 1.0;  // 1 N above tmin: yellow, as a contact arrow with 1 N to spare
  r.Render(s.m, s.d);
  const Pixel one_newton = PixelAt(s, r, mid);
  EXPECT_TRUE(one_newton.r > 60 && one_newton.g > 0.7 * one_newton.r && one_newton.b < 0.3 * one_newton.r)
      << one_newton.r << " " << one_newton.g << " " << one_newton.b;
  tensions->tensions()[0].tension = 5.0;  // 5 N from either bound: green
  r.Render(s.m, s.d);
  EXPECT_TRUE(test::GreenDominant(PixelAt(s, r, mid)));
  tensions->tensions()[0].tension = 12.0;  // above tmax: magenta
  r.Render(s.m, s.d);
  const Pixel violated = PixelAt(s, r, mid);
  EXPECT_TRUE(violated.r > 2 * violated.g && violated.b > 2 * violated.g) << violated.r << " " << violated.b;
  tensions->tensions()[0].tendon_id = 99;
  EXPECT_THROW(r.Render(s.m, s.d), std::out_of_range);
}

TEST(Overlays, StatusTextChangesOnlyTheTopRows) {
  Scene s;
  OffscreenRenderer r(s.m, FrontCamera());
  const std::vector<uint8_t> plain = r.Render(s.m, s.d);
  auto status = std::make_shared<StatusTextOverlay>();
  status->set_tracking_error(1.5e-3);
  r.AddOverlay(status);
  const std::vector<uint8_t>& text = r.Render(s.m, s.d);
  const int W = r.width(), H = r.height();
  int changed_top_left = 0, changed_elsewhere = 0;
  for (int row = 0; row < H; ++row) {
    for (int col = 0; col < W; ++col) {
      const size_t i = (static_cast<size_t>(row) * W + col) * 3;
      const bool diff = plain[i] != text[i] || plain[i + 1] != text[i + 1] || plain[i + 2] != text[i + 2];
      if (!diff) continue;
      (row < H / 4 ? changed_top_left : changed_elsewhere)++;
    }
  }
  EXPECT_GT(changed_top_left, 50);
  EXPECT_EQ(changed_elsewhere, 0);
  EXPECT_EQ(FormatStatusLine(1.25, std::nan("")), "t = 1.250 s");
  EXPECT_EQ(FormatStatusLine(0.5, 2.5e-3), "t = 0.500 s   tracking error 2.500 mm");
  EXPECT_EQ(FormatStatusLine(0.5, 9.6e-5, M_PI / 180.0 * 0.36), "t = 0.500 s   tracking error 0.096 mm, 0.36 deg");
}

}  // namespace
}  // namespace biomorph
