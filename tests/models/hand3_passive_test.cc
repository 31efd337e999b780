// Scenario: the default hand (models/hand3.xml) left to itself under gravity, every motor at
// q = 0 and no controller. Held together only by the plugin's rolling springs and its tendons
// (whose rest lengths are the initial lengths), it must stay whole and stable with the explicit
// timestep: bounds over the whole simulation on the springs' deflections, the object's travel and
// the final motion.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {
namespace {

TEST(Hand3PassiveTest, HangsTogetherUnderGravityWithMotorsAtRest) {
  ModelPtr model = LoadModel(std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml");
  const mjModel* m = model.get();
  mjData* d = mj_makeData(m);
  const Plant p(m);
  const int object = mj_name2id(m, mjOBJ_BODY, "object");
  ASSERT_GE(object, 0);
  mj_forward(m, d);
  const double z0 = d->xpos[3 * object + 2];

  const double duration = 0.5;  // s: several periods of the slowest finger mode (~0.1 s)
  const int steps = static_cast<int>(std::lround(duration / m->opt.timestep));
  double worst_deflection = 0.0, worst_travel = 0.0;
  for (int s = 0; s < steps; ++s) {
    mj_step(m, d);
    for (int i = 0; i < m->nv; ++i) ASSERT_TRUE(std::isfinite(d->qvel[i])) << "step " << s;
    for (int c = 0; c < p.num_contacts(); ++c) {
      const ContactView v = p.contact(d, c);
      worst_deflection = std::max(worst_deflection, v.deflection().head<3>().norm());
    }
    worst_travel = std::max(worst_travel, std::abs(d->xpos[3 * object + 2] - z0));
  }
  // Gravity on 80 g of object and 46 g per finger: the springs give a fraction of a mm.
  EXPECT_LT(worst_deflection, 2e-4) << "m";
  EXPECT_LT(worst_travel, 2e-3) << "m";
  // Damped: the motion has died down at the end (metres per second, radians per second).
  double fastest = 0.0;
  for (int i = 0; i < m->nv; ++i) fastest = std::max(fastest, std::abs(d->qvel[i]));
  EXPECT_LT(fastest, 1e-2);
  EXPECT_EQ(d->ncon, 0) << "nothing touches the floor";
  mj_deleteData(d);
}

}  // namespace
}  // namespace biomorph
