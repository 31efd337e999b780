// The generalized forces the plugin adds to qfrc_passive are exactly the reported wrenches
// (equal and opposite, at the reported point) and tendon tensions: recomputed here with
// MuJoCo's mj_applyFT and ten_J on top of MuJoCo's own passive forces (the same state on the
// scene without its <extension>), for free bodies (the plugin's direct path) and for a body on a
// hinge joint (the plugin's mj_applyFT path).
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

void CheckAppliedForces(const std::string& path, int steps) {
  ModelPtr model = LoadModel(path);
  ModelPtr plain = test::LoadPlain(path, false);
  const mjModel* m = model.get();
  const Plant p(m);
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

  std::vector<double> expected = test::MuJoCoPassive(plain.get(), m, d.get());
  double scale = 0.0;
  for (int k = 0; k < p.num_contacts(); ++k) {
    const ContactView c = p.contact(d.get(), k);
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
  for (int j = 0; j < p.num_tendons(); ++j) {
    const TendonView t = p.tendon(d.get(), j);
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
  CheckAppliedForces(test::TestModelPath("pendulum_contact.xml"), 300);
}

}  // namespace
}  // namespace biomorph
