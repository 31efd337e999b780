// The generalized forces the plugin adds to qfrc_passive are exactly the reported wrenches
// (equal and opposite, at the reported point) and tendon tensions: recomputed here with
// MuJoCo's mj_applyFT on top of MuJoCo's own passive forces (the same state on the scene without
// its <extension>), for free bodies (the plugin's direct path) and for a body on a hinge joint
// (the plugin's mj_applyFT path). A tendon's force is recomputed from its sites alone: the
// tension pulling every site toward its neighbours on the path (tests/tendon_path_util.h), not
// from MuJoCo's tendon Jacobian, whose compressed rows the plugin walks. The default hand (24
// tendons through sheath sites on up to three bones each) runs with MuJoCo's dense and sparse
// Jacobian settings; MuJoCo 4.1 keeps ten_J in compressed rows under both, so the plugin has one
// row walk, and both settings are run so that a split would be seen.
#include <cmath>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"
#include "tests/tendon_path_util.h"

namespace biomorph {
namespace {

// jacobian: MuJoCo's mjtJacobian setting for the run (mjJAC_AUTO: the model's).
void CheckAppliedForces(const std::string& path, int steps, int jacobian = mjJAC_AUTO) {
  ModelPtr model = LoadModel(path);
  ModelPtr plain = test::LoadPlain(path, false);
  mjModel* m = model.get();
  if (jacobian != mjJAC_AUTO) {
    m->opt.jacobian = jacobian;
    ASSERT_EQ(mj_isSparse(m), jacobian == mjJAC_SPARSE);
  }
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
  int taut = 0;
  for (int j = 0; j < p.num_tendons(); ++j) {
    const TendonView t = p.tendon(d.get(), j);
    const int tendon = t.constants->config.tendon;
    ASSERT_FALSE(test::TendonSites(m, tendon).empty()) << "a tendon through sites only";
    // The site path is the tendon MuJoCo measures.
    EXPECT_NEAR(test::SitePathLength(m, d.get(), tendon), d->ten_length[tendon], 1e-12);
    test::AddSitePathForce(m, d.get(), tendon, t.tension(), expected.data());
    scale = std::max(scale, t.tension());
    taut += t.tension() > 0.0;
  }
  if (p.num_tendons() > 0) {
    EXPECT_GT(taut, 0) << "some tendon should pull";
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

TEST(PluginAppliedForces, TheHandsTendonsWithDenseAndSparseJacobians) {
  CheckAppliedForces(test::ModelPath("hand3.xml"), 100, mjJAC_DENSE);
  CheckAppliedForces(test::ModelPath("hand3.xml"), 100, mjJAC_SPARSE);
}

TEST(PluginAppliedForces, JointedBodyThroughMjApplyFT) {
  CheckAppliedForces(test::TestModelPath("pendulum_contact.xml"), 300);
}

}  // namespace
}  // namespace biomorph
