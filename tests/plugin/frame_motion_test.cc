// The contact frame's reported motion (ContactView::origin_velocity, angular_velocity: the bodies'
// motion and the anchors rolling at eta') against the frame's own motion in time: central
// differences of origin() and rotation() at +-dt, the state moved at constant q' and the contact
// coordinates integrated there by the plugin itself (an mj_forward at a later time advances them).
// At an arbitrary velocity of the default hand's bones and object every contact slides, rolls and
// spins, so every term of the motion counts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "tests/motion_util.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

struct Mismatch {
  double linear = 0.0, angular = 0.0;  // largest over the contacts (m/s, rad/s)
};

Mismatch FrameMotionMismatch(const mjModel* m, const mjData* d, const Plant& plant, double dt) {
  const DataPtr ahead = test::MovedAlongTheMotion(m, d, dt, +1.0);
  const DataPtr behind = test::MovedAlongTheMotion(m, d, dt, -1.0);
  Mismatch out;
  for (int k = 0; k < plant.num_contacts(); ++k) {
    const ContactView now = plant.contact(d, k), a = plant.contact(ahead.get(), k), b = plant.contact(behind.get(), k);
    const Vec3 v = (a.origin() - b.origin()) / (2 * dt);
    const Vec3 w = LogSO3(a.rotation() * b.rotation().transpose()) / (2 * dt);
    out.linear = std::max(out.linear, (now.origin_velocity() - v).norm());
    out.angular = std::max(out.angular, (now.angular_velocity() - w).norm());
  }
  return out;
}

TEST(ContactFrameMotion, IsTheRateOfTheContactFramesOriginAndAxesAtAnArbitraryVelocity) {
  ModelPtr model = LoadModel(test::ModelPath("hand3.xml"));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr data = MakeData(m);
  mjData* d = data.get();
  mj_forward(m, d);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uniform(-0.5, 0.5);
  for (int i = 0; i < m->nv; ++i) d->qvel[i] = uniform(rng);
  mj_forward(m, d);  // the same time: the rates and the frames' motion at this velocity

  double v_min = INFINITY, w_min = INFINITY, v_max = 0.0, w_max = 0.0;
  for (int k = 0; k < plant.num_contacts(); ++k) {
    const ContactView c = plant.contact(d, k);
    ASSERT_TRUE(c.eta_dot().allFinite()) << c.name();
    v_min = std::min(v_min, c.origin_velocity().norm());
    w_min = std::min(w_min, c.angular_velocity().norm());
    v_max = std::max(v_max, c.origin_velocity().norm());
    w_max = std::max(w_max, c.angular_velocity().norm());
  }
  EXPECT_GT(v_min, 1e-3) << "every frame moves (m/s)";
  EXPECT_GT(w_min, 1e-2) << "every frame turns (rad/s)";

  // The mismatch is the central differences' own error, O(dt^2): it falls 4x as dt halves (steps
  // long enough for the truncation to stand well above the positions' round-off, ~1e-13 m/s).
  const Mismatch coarse = FrameMotionMismatch(m, d, plant, 1.6e-4);
  const Mismatch fine = FrameMotionMismatch(m, d, plant, 8e-5);
  std::printf("mismatch %.3g m/s, %.3g rad/s (dt = 1.6e-4 s); %.3g m/s, %.3g rad/s (8e-5 s)\n", coarse.linear,
              coarse.angular, fine.linear, fine.angular);
  EXPECT_LT(fine.linear, 1e-8 * v_max);
  EXPECT_LT(fine.angular, 1e-8 * w_max);
  EXPECT_GT(coarse.linear / fine.linear, 3.0);
  EXPECT_LT(coarse.linear / fine.linear, 5.0);
  EXPECT_GT(coarse.angular / fine.angular, 3.0);
  EXPECT_LT(coarse.angular / fine.angular, 5.0);
}

}  // namespace
}  // namespace biomorph
