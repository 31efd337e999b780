// A contact sees only the relative motion of its two bodies: moving both as one rigid body
// (a common twist of every free body of the default hand) changes no spring force and gives no
// contact-coordinate rate, for every contact whose two bodies are free (the hand's pip, dip and tip
// contacts; the mcp contacts have a static metacarpal). The spring's damping acts on the relative
// velocity at the contact point and the relative angular velocity (eq. 2.16 with damping), and
// Montana's rates on the relative twist.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

bool IsFree(const mjModel* m, int body) {
  return m->body_jntnum[body] == 1 && m->jnt_type[m->body_jntadr[body]] == mjJNT_FREE;
}

TEST(PluginRigidMotion, MovingBothBodiesAsOneChangesNoContactForce) {
  ModelPtr model = LoadModel(test::ModelPath("hand3.xml"));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr d = MakeData(m);
  mj_forward(m, d.get());
  std::vector<Vec6> at_rest;
  for (int j = 0; j < plant.num_contacts(); ++j) at_rest.push_back(plant.contact(d.get(), j).force());

  // One twist for every free body: angular velocity w (world), the point c moving with v.
  const Vec3 w(0.7, -1.1, 0.4), v(0.02, 0.05, -0.03), c(0.01, -0.02, 0.12);
  for (int b = 1; b < m->nbody; ++b) {
    if (!IsFree(m, b)) continue;
    const int dof = m->jnt_dofadr[m->body_jntadr[b]];
    const Vec3 x(d->xpos + 3 * b);
    const Vec3 linear = v + w.cross(x - c);  // the body origin's velocity, world
    const Vec3 angular = ToMat3(d->xmat + 9 * b).transpose() * w;  // body frame (MuJoCo's free joint)
    for (int k = 0; k < 3; ++k) {
      d->qvel[dof + k] = linear(k);
      d->qvel[dof + 3 + k] = angular(k);
    }
  }
  mj_forward(m, d.get());  // the same time: the plugin evaluates without integrating

  int checked = 0;
  for (int j = 0; j < plant.num_contacts(); ++j) {
    const ContactView contact = plant.contact(d.get(), j);
    const ContactConfig& config = contact.constants->config;
    if (!IsFree(m, config.side[0].body) || !IsFree(m, config.side[1].body)) continue;
    ++checked;
    const double scale = at_rest[j].norm();
    EXPECT_LT((contact.force() - at_rest[j]).norm(), 1e-12 * scale) << contact.name();
    EXPECT_LT(contact.eta_dot().norm(), 1e-12) << contact.name() << " (rad/s)";
  }
  EXPECT_EQ(checked, 9);
}

}  // namespace
}  // namespace biomorph
