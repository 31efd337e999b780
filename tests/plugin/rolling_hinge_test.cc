// A 1-DoF rolling hinge held by an antagonistic tendon pair: moving the motors rotates the bone
// about the rolling axis and nothing else. The tendons' insertions are offset along the axis, so
// they load the blocked rotations; the hinge's rotational springs must keep those below the
// bound stated here: twice the static estimate (offset moment of the tensions) / mu_r.
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

TEST(RollingHinge, MotorsRotateTheBoneAboutTheRollingAxisOnly) {
  ModelPtr model = LoadModel(test::ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  const Plant p(m);
  DataPtr d = MakeData(m);
  const int phalanx = mj_name2id(m, mjOBJ_BODY, "phalanx");
  const int flexor = p.TendonIndex("flexor"), extensor = p.TendonIndex("extensor");
  ASSERT_GE(flexor, 0);
  ASSERT_GE(extensor, 0);
  const int flexor_motor = p.tendon(d.get(), flexor).constants->config.motor;
  const int extensor_motor = p.tendon(d.get(), extensor).constants->config.motor;
  const double mu_r = p.contact(d.get(), 0).constants->config.spring.mu_r;
  const double axial_offset = 0.003;  // the insertions' offset along the axis (m), see the model

  for (int i = 0; i < 1000; ++i) mj_step(m, d.get());  // settle onto the preloads
  mj_forward(m, d.get());
  const Mat3 R0 = ToMat3(d->xmat + 9 * phalanx);
  const Vec3 x0 = ToVec3(d->xpos + 3 * phalanx);

  double max_blocked = 0.0, bound = 0.0, max_axial = 0.0, max_roll = 0.0;
  auto run = [&](double target, double duration) {
    const int n = static_cast<int>(duration / m->opt.timestep);
    const double start = d->ctrl[extensor_motor];
    for (int i = 0; i < n; ++i) {
      // Flex: pull the flexor in by q, pay the extensor out by q (smooth ramp, half the time).
      const double s = std::min(1.0, 2.0 * i / n);
      const double q = start + (target - start) * (3 * s * s - 2 * s * s * s);
      d->ctrl[flexor_motor] = -q;
      d->ctrl[extensor_motor] = q;
      mj_step(m, d.get());
      const Vec3 r = test::RotationFrom(R0, d.get(), phalanx);
      max_blocked = std::max(max_blocked, std::hypot(r.x(), r.z()));
      max_roll = std::max(max_roll, std::abs(r.y()));
      max_axial = std::max(max_axial, std::abs(d->xpos[3 * phalanx + 1] - x0.y()));
      const double tensions = p.tendon(d.get(), flexor).tension() + p.tendon(d.get(), extensor).tension();
      bound = std::max(bound, 2.0 * tensions * axial_offset / mu_r);
    }
  };
  run(0.003, 0.3);   // flex
  const double flexed = test::RotationFrom(R0, d.get(), phalanx).y();
  run(-0.003, 0.5);  // extend past the start
  const double extended = test::RotationFrom(R0, d.get(), phalanx).y();
  run(0.0, 0.3);     // back
  const Vec3 back = test::RotationFrom(R0, d.get(), phalanx);

  std::printf("roll: flexed %.4f rad, extended %.4f rad, back %.2e rad\n", flexed, extended,
              back.y());
  std::printf("blocked rotation max %.3e rad (bound %.3e rad), axial drift %.3e m\n", max_blocked,
              bound, max_axial);
  EXPECT_GT(flexed, 0.2);  // the bone rolled (flexion about +y)
  EXPECT_LT(extended, -0.2);
  EXPECT_LT(std::abs(back.y()), 0.02);
  EXPECT_GT(max_roll, 0.2);
  EXPECT_GT(max_blocked, 0.0);
  EXPECT_LT(max_blocked, bound);
  EXPECT_LT(bound, 0.01);          // the stated bound is itself small
  EXPECT_LT(max_axial, 1e-4);      // no sliding along the axis (translations are springs too)
  const ContactView c = p.contact(d.get(), 0);
  EXPECT_EQ(c.status(), ContactStatus::kOk);
  EXPECT_GT(c.force()(2), 0.0);
}

}  // namespace
}  // namespace biomorph
