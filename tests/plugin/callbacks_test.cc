// Several models and several mjData at once; callbacks installed before the plugin keep working;
// MuJoCo's compile-time test step only chains.
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/mujoco/state_layout.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::DataPtr;
using test::MakeData;
using test::ModelPath;

bool SameState(const mjModel* m, const mjData* a, const mjData* b) {
  return std::memcmp(a->qpos, b->qpos, sizeof(mjtNum) * m->nq) == 0 &&
         std::memcmp(a->qvel, b->qvel, sizeof(mjtNum) * m->nv) == 0 &&
         std::memcmp(a->userdata, b->userdata, sizeof(mjtNum) * m->nuserdata) == 0;
}

void Drive(const mjModel* m, mjData* d, int step) {
  // The hinge's motors move; the others have no actuators.
  for (int i = 0; i < m->nu; ++i) d->ctrl[i] = (i % 2 ? -1.0 : 1.0) * 0.002 * std::sin(1e-3 * step);
}

TEST(PluginCallbacks, SeveralModelsAndSeveralDataAtOnce) {
  ModelPtr sphere = LoadModel(ModelPath("sphere_plane.xml"));
  ModelPtr hinge = LoadModel(ModelPath("rolling_hinge.xml"));
  ModelPtr saddle = LoadModel(ModelPath("saddle_joint.xml"));
  const PluginInstance* ps = FindInstance(sphere.get());
  const PluginInstance* ph = FindInstance(hinge.get());
  ASSERT_NE(ps, nullptr);
  ASSERT_NE(ph, nullptr);
  EXPECT_NE(ps, ph);
  EXPECT_EQ(ps->contacts[0].config.name, "ball_floor");
  EXPECT_EQ(ph->contacts[0].config.name, "mcp");
  EXPECT_EQ(ph->tendons.size(), 2u);
  EXPECT_EQ(FindInstance(saddle.get())->tendons.size(), 4u);

  // Interleaved: two data of the sphere (one pushed), one hinge, one saddle.
  DataPtr s1 = MakeData(sphere.get()), s2 = MakeData(sphere.get());
  DataPtr h1 = MakeData(hinge.get()), q1 = MakeData(saddle.get());
  s2->qvel[4] = 5.0;  // s2 rolls, s1 rests
  for (int i = 0; i < 1000; ++i) {
    mj_step(sphere.get(), s1.get());
    Drive(hinge.get(), h1.get(), i);
    mj_step(hinge.get(), h1.get());
    mj_step(sphere.get(), s2.get());
    mj_step(saddle.get(), q1.get());
  }
  // Each alone, in sequence, from fresh data: bit-identical.
  DataPtr s1a = MakeData(sphere.get()), s2a = MakeData(sphere.get());
  DataPtr h1a = MakeData(hinge.get()), q1a = MakeData(saddle.get());
  s2a->qvel[4] = 5.0;
  for (int i = 0; i < 1000; ++i) mj_step(sphere.get(), s1a.get());
  for (int i = 0; i < 1000; ++i) mj_step(sphere.get(), s2a.get());
  for (int i = 0; i < 1000; ++i) {
    Drive(hinge.get(), h1a.get(), i);
    mj_step(hinge.get(), h1a.get());
  }
  for (int i = 0; i < 1000; ++i) mj_step(saddle.get(), q1a.get());
  EXPECT_TRUE(SameState(sphere.get(), s1.get(), s1a.get()));
  EXPECT_TRUE(SameState(sphere.get(), s2.get(), s2a.get()));
  EXPECT_TRUE(SameState(hinge.get(), h1.get(), h1a.get()));
  EXPECT_TRUE(SameState(saddle.get(), q1.get(), q1a.get()));
  // And the two sphere data really differ (their own state).
  EXPECT_GT(std::abs(s2->qpos[0] - s1->qpos[0]), 1e-3);
}

// ---- callbacks installed before the plugin ----

int g_user_passive_calls = 0;
const mjModel* g_user_force_model = nullptr;
int g_user_filter_calls = 0;
int g_rejected_geom = -1;

void UserPassive(const mjModel* m, mjData* d) {
  ++g_user_passive_calls;
  if (m == g_user_force_model) d->qfrc_passive[0] += 1.0;  // a known extra force
}

int UserFilter(const mjModel*, mjData*, int g1, int g2) {
  ++g_user_filter_calls;
  return (g1 == g_rejected_geom || g2 == g_rejected_geom) ? 1 : 0;
}

TEST(PluginCallbacks, PreviouslyInstalledCallbacksAreChained) {
  mjcb_passive = &UserPassive;
  mjcb_contactfilter = &UserFilter;
  g_user_passive_calls = 0;

  // Loading compiles and runs MuJoCo's test step: the user's callback runs (chained or not),
  // the plugin does nothing for the not-yet-attached model.
  ModelPtr attached = LoadModel(std::string(BIOMORPH_PLUGIN_TEST_MODEL_DIR) + "/filter_scene.xml");
  EXPECT_GT(g_user_passive_calls, 0);
  EXPECT_EQ(mjcb_passive, &PassiveCallback);
  EXPECT_EQ(mjcb_contactfilter, &ContactFilterCallback);

  // A model loaded after the plugin is installed: MuJoCo's test step calls the plugin's callback
  // with a model it does not know; it only chains.
  const int before = g_user_passive_calls;
  test::PlainModelPtr plain =
      test::LoadPlain(std::string(BIOMORPH_PLUGIN_TEST_MODEL_DIR) + "/filter_scene.xml");
  ASSERT_NE(plain, nullptr);
  EXPECT_GT(g_user_passive_calls, before);
  EXPECT_EQ(FindInstance(plain.get()), nullptr);

  // Passive: the user's force still arrives, for the attached and the plain model.
  g_user_force_model = attached.get();
  DataPtr d = MakeData(attached.get());
  mj_forward(attached.get(), d.get());
  std::vector<mjtNum> with_user(d->qfrc_passive, d->qfrc_passive + attached->nv);
  g_user_force_model = nullptr;
  mj_forward(attached.get(), d.get());
  EXPECT_NEAR(with_user[0] - d->qfrc_passive[0], 1.0, 1e-12);
  EXPECT_TRUE(StateInitialized(d.get()));  // the plugin ran too

  g_user_force_model = plain.get();
  DataPtr dp = MakeData(plain.get());
  mj_forward(plain.get(), dp.get());
  EXPECT_DOUBLE_EQ(dp->qfrc_passive[0], 1.0);  // only the user's force: the plugin is not attached
  EXPECT_FALSE(StateInitialized(dp.get()));
  g_user_force_model = nullptr;

  // Filter: non-owned pairs get the user's answer (here: reject the box), owned pairs stay off.
  const int box = mj_name2id(plain.get(), mjOBJ_GEOM, "box");
  const int table = mj_name2id(plain.get(), mjOBJ_GEOM, "table");
  auto touches = [](const mjModel* m, mjData* data, int a, int b) {
    mj_forward(m, data);
    for (int c = 0; c < data->ncon; ++c) {
      const int g1 = data->contact[c].geom1, g2 = data->contact[c].geom2;
      if ((g1 == a && g2 == b) || (g1 == b && g2 == a)) return true;
    }
    return false;
  };
  // Put the box on the table in both models.
  const int box_body = plain->geom_bodyid[box];
  const int qadr = plain->jnt_qposadr[plain->body_jntadr[box_body]];
  dp->qpos[qadr + 2] = 0.119;
  d->qpos[qadr + 2] = 0.119;
  g_rejected_geom = -1;
  g_user_filter_calls = 0;
  EXPECT_TRUE(touches(plain.get(), dp.get(), box, table));
  EXPECT_TRUE(touches(attached.get(), d.get(), box, table));
  EXPECT_GT(g_user_filter_calls, 0);
  g_rejected_geom = box;
  EXPECT_FALSE(touches(plain.get(), dp.get(), box, table));
  EXPECT_FALSE(touches(attached.get(), d.get(), box, table));
  g_rejected_geom = -1;
  const int floor = mj_name2id(plain.get(), mjOBJ_GEOM, "floor");
  const int ball = mj_name2id(plain.get(), mjOBJ_GEOM, "ball");
  EXPECT_TRUE(touches(plain.get(), dp.get(), floor, ball));      // user's filter: collide
  EXPECT_FALSE(touches(attached.get(), d.get(), floor, ball));   // owned by the plugin

  // Detaching the last model restores the user's callbacks.
  attached.reset();
  EXPECT_EQ(mjcb_passive, &UserPassive);
  EXPECT_EQ(mjcb_contactfilter, &UserFilter);
  mjcb_passive = nullptr;
  mjcb_contactfilter = nullptr;
}

TEST(PluginCallbacks, DetachRestoresAndReattachReplaces) {
  mjcb_passive = nullptr;
  mjcb_contactfilter = nullptr;
  mjModel* raw = nullptr;
  {
    ModelPtr model = LoadModel(ModelPath("sphere_plane.xml"));
    raw = model.get();
    const PluginInstance* first = FindInstance(raw);
    const PluginInstance& second = Attach(raw, "again.xml");  // replaces the configuration
    EXPECT_EQ(FindInstance(raw), &second);
    EXPECT_EQ(second.model_path, "again.xml");
    (void)first;
    DataPtr d = MakeData(raw);
    mj_step(raw, d.get());
    EXPECT_TRUE(StateInitialized(d.get()));
    Detach(raw);
    EXPECT_EQ(FindInstance(raw), nullptr);
    EXPECT_EQ(mjcb_passive, nullptr);
    EXPECT_EQ(mjcb_contactfilter, nullptr);
    // A detached model steps as plain MuJoCo: the state is no longer touched.
    const double stamp = d->userdata[layout::kHeaderTime];
    mj_step(raw, d.get());
    EXPECT_EQ(d->userdata[layout::kHeaderTime], stamp);
    Attach(raw, "sphere_plane.xml");
    EXPECT_NE(FindInstance(raw), nullptr);
  }  // ModelPtr detaches and deletes
  EXPECT_EQ(mjcb_passive, nullptr);
}

TEST(PluginCallbacks, ACallbackThatCallsThePluginBackDoesNotRecurse) {
  // A user callback installed AFTER the plugin that chains to it (the documented contract).
  static mjfGeneric plugin_passive = nullptr;
  static int calls = 0;
  ModelPtr model = LoadModel(ModelPath("sphere_plane.xml"));
  plugin_passive = mjcb_passive;
  mjcb_passive = [](const mjModel* m, mjData* d) {
    ++calls;
    plugin_passive(m, d);
  };
  DataPtr d = MakeData(model.get());
  mj_step(model.get(), d.get());
  EXPECT_EQ(calls, 1);
  EXPECT_TRUE(StateInitialized(d.get()));
  mjcb_passive = plugin_passive;
}

}  // namespace
}  // namespace biomorph
