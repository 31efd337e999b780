// The generalized forces the plugin adds to qfrc_passive are exactly the reported wrenches
// (equal and opposite, at the reported point) and tendon tensions: recomputed here with
// MuJoCo's mj_applyFT and ten_J, for free bodies (the plugin's direct path) and for a body on a
// hinge joint (the plugin's mj_applyFT path).
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::DataPtr;
using test::MakeData;

// qfrc_passive of MuJoCo alone (no plugin callback) at d's state.
std::vector<double> MuJoCoPassive(const mjModel* m, mjData* d) {
  mjfGeneric saved = mjcb_passive;
  mjcb_passive = nullptr;
  mj_forward(m, d);
  std::vector<double> q(d->qfrc_passive, d->qfrc_passive + m->nv);
  mjcb_passive = saved;
  return q;
}

void CheckAppliedForces(const std::string& path, int steps) {
  ModelPtr model = LoadModel(path);
  const mjModel* m = model.get();
  const PluginInstance& p = *FindInstance(m);
  DataPtr d = MakeData(m);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = 0.05 * u(rng);  // deflect and move the springs
  for (int i = 0; i < steps; ++i) {
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 0.001 * u(rng);
    mj_step(m, d.get());
  }
  mj_forward(m, d.get());
  const std::vector<double> plugin(d->qfrc_passive, d->qfrc_passive + m->nv);

  std::vector<double> expected = MuJoCoPassive(m, d.get());
  mj_forward(m, d.get());  // the plugin's outputs again (same time: no integration)
  double scale = 0.0;
  for (size_t k = 0; k < p.contacts.size(); ++k) {
    const ContactView c = GetContact(p, d.get(), static_cast<int>(k));
    const Mat3 R = c.rotation();
    const Vec3 F = R * c.force().head<3>(), M = R * c.force().tail<3>();
    scale = std::max(scale, F.norm());
    mjtNum f[3] = {F(0), F(1), F(2)}, t[3] = {M(0), M(1), M(2)}, pt[3];
    for (int i = 0; i < 3; ++i) pt[i] = c.origin()(i);
    const int body_o = c.constants->config.side[1].body, body_f = c.constants->config.side[0].body;
    mj_applyFT(m, d.get(), f, t, pt, body_o, expected.data());
    for (int i = 0; i < 3; ++i) {
      f[i] = -f[i];
      t[i] = -t[i];
    }
    mj_applyFT(m, d.get(), f, t, pt, body_f, expected.data());
  }
  for (size_t j = 0; j < p.tendons.size(); ++j) {
    const TendonView t = GetTendon(p, d.get(), static_cast<int>(j));
    test::AddTendonRow(m, d.get(), t.constants->config.tendon, -t.tension(), &expected);
    scale = std::max(scale, t.tension());
  }
  ASSERT_GT(scale, 1e-3) << "the scene should load its springs";
  for (int i = 0; i < m->nv; ++i) {
    EXPECT_NEAR(plugin[i], expected[i], 1e-12 * (1.0 + scale)) << path << " dof " << i;
  }
}

TEST(PluginAppliedForces, FreeBodiesAndTendons) {
  CheckAppliedForces(test::ModelPath("saddle_joint.xml"), 300);
  CheckAppliedForces(test::ModelPath("rolling_hinge.xml"), 300);
}

TEST(PluginAppliedForces, JointedBodyThroughMjApplyFT) {
  CheckAppliedForces(std::string(BIOMORPH_PLUGIN_TEST_MODEL_DIR) + "/pendulum_contact.xml", 300);
}

}  // namespace
}  // namespace biomorph
