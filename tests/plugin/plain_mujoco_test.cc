// Plain MuJoCo loads the plugin: this program links only MuJoCo (no biomorph code, no biomorph
// header), loads the built plugin library with mj_loadPluginLibrary and models/hand3.xml with
// mj_loadXML, and simulates the default hand with every motor at rest (ctrl = 0, MuJoCo's reset
// value): the preloaded grasp holds the ball. The same file without its <extension> drops it.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

namespace {

const std::string kHand = std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml";

class PlainMuJoCo : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { mj_loadPluginLibrary(BIOMORPH_PLUGIN_LIBRARY); }
};

struct Drift {
  double largest = 0.0;  // largest distance of the ball's centre from where it started (m)
  double final_speed = 0.0;
};

// Simulates `seconds` of m from its initial state with the motors at rest.
Drift Hold(const mjModel* m, double seconds) {
  mjData* d = mj_makeData(m);
  const int object = mj_name2id(m, mjOBJ_BODY, "object");
  EXPECT_GE(object, 0);
  mj_forward(m, d);
  const double x0[3] = {d->xpos[3 * object], d->xpos[3 * object + 1], d->xpos[3 * object + 2]};
  Drift drift;
  const int steps = static_cast<int>(std::lround(seconds / m->opt.timestep));
  for (int i = 0; i < steps; ++i) {
    mj_step(m, d);
    const double* x = d->xpos + 3 * object;
    drift.largest = std::max(drift.largest, std::hypot(x[0] - x0[0], x[1] - x0[1], x[2] - x0[2]));
  }
  const int dof = m->jnt_dofadr[m->body_jntadr[object]];
  drift.final_speed = std::hypot(d->qvel[dof], d->qvel[dof + 1], d->qvel[dof + 2]);
  mj_deleteData(d);
  return drift;
}

TEST_F(PlainMuJoCo, LoadsTheLibraryAndRegistersBothPlugins) {
  int slot = -1;
  EXPECT_NE(mjp_getPlugin("biomorph.contact", &slot), nullptr);
  EXPECT_NE(mjp_getPlugin("biomorph.tendon", &slot), nullptr);
}

TEST_F(PlainMuJoCo, ThePreloadedGraspHoldsTheBallWithTheMotorsAtRest) {
  char error[2000] = "";
  mjModel* m = mj_loadXML(kHand.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->nplugin, 12 + 24);  // one instance per contact and per tendon
  EXPECT_EQ(m->npluginstate, 12 * 21);  // contact_state::kSize numbers per contact
  for (int a = 0; a < m->nu; ++a) EXPECT_EQ(m->actuator_gainprm[a * mjNGAIN], 0.0) << "motors make no force";
  // The ball (80 g) rests in three fingertips pressed by the tendons' preloads, which the
  // generator computed for the static equilibrium of the initial pose under gravity: it stays
  // put to within a micrometre (measured: ~1e-11 m). Without the plugin's forces it would fall
  // 4.9 m in that second (to the floor, 72 mm below).
  const Drift held = Hold(m, 1.0);
  std::printf("ball: largest drift %.3e m, final speed %.3e m/s\n", held.largest, held.final_speed);
  EXPECT_LT(held.largest, 1e-6);
  EXPECT_LT(held.final_speed, 1e-6);
  mj_deleteModel(m);
}

TEST_F(PlainMuJoCo, WithoutItsPluginInstancesTheHandDropsTheBall) {
  std::ifstream in(kHand);
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  // The element, not the header comment's mention of it.
  const size_t begin = xml.find("\n  <extension>"), end = xml.find("</extension>");
  ASSERT_NE(begin, std::string::npos);
  xml.erase(begin, end + std::string("</extension>").size() - begin);
  const std::string path = ::testing::TempDir() + "/hand3_without_extension.xml";
  std::ofstream(path) << xml;
  char error[2000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  ASSERT_NE(m, nullptr) << error;
  EXPECT_EQ(m->nplugin, 0);
  EXPECT_GT(Hold(m, 0.2).largest, 0.05);  // the bones fall apart, the ball falls to the floor
  mj_deleteModel(m);
}

}  // namespace
