// A sphere (R = 0.02 m) rolled on a plane by an applied torque for more than 10 revolutions:
// with the plugin's rolling contact the distance travelled by the centre equals R times the
// rotation angle to 1e-6 relative (no creep). The same scene on MuJoCo's own condim-6 soft
// contact (the file without its <extension> and <exclude>) is run beside it and its slip printed
// (not asserted).
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

struct RollResult {
  double distance = 0.0;  // x travelled by the centre (m)
  double angle = 0.0;     // rotation about world y (rad), unwrapped
  double max_tilt = 0.0;  // largest rotation about other axes (rad)
};

// Torque tau about world y for t_push seconds, then coasting, until `revolutions` are done.
RollResult Roll(const mjModel* m, mjData* d, double revolutions) {
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  const double tau = 8.4e-3;   // N m: angular acceleration about 500 rad/s^2 while rolling
  const double t_push = 0.2;   // s
  const double x0 = d->qpos[0];
  double angle = 0.0;
  double previous = 0.0;  // 2 atan2(q_y, q_w), unwrapped step by step
  RollResult r;
  const int max_steps = static_cast<int>(3.0 / m->opt.timestep);
  for (int i = 0; i < max_steps && angle < revolutions * 2.0 * M_PI; ++i) {
    d->xfrc_applied[6 * ball + 4] = d->time < t_push ? tau : 0.0;
    mj_step(m, d);
    const double current = 2.0 * std::atan2(d->qpos[5], d->qpos[3]);
    angle += std::remainder(current - previous, 2.0 * M_PI);
    previous = current;
    r.max_tilt = std::max(r.max_tilt, std::hypot(d->qpos[4], d->qpos[6]) * 2.0);
  }
  // Let the last transient of the tangential spring die out (coasting at constant speed).
  for (int i = 0; i < static_cast<int>(0.05 / m->opt.timestep); ++i) {
    mj_step(m, d);
    const double current = 2.0 * std::atan2(d->qpos[5], d->qpos[3]);
    angle += std::remainder(current - previous, 2.0 * M_PI);
    previous = current;
  }
  r.distance = d->qpos[0] - x0;
  r.angle = angle;
  return r;
}

// With passive_rolling the anchors' advance does no work, and a pressed ball driven by a torque
// creeps instead: the energy-neutral rolling pivots inside the compressed band, so the slip lies
// between 0 and the compression over the radius (delta / R ~ 1.5e-3 here; measured 6.2e-4, all of
// it while the torque shears the contact).
TEST(SphereRolling, PassiveRollingCreepsLessThanTheCompressionOverTheRadius) {
  const double R = 0.02;
  int edited = 0;
  const std::string path =
      test::WithKeyOnEveryContact("sphere_plane.xml", "passive_rolling", "true", "sphere_plane_passive.xml", &edited);
  ASSERT_GT(edited, 0);
  ModelPtr model = LoadModel(path);
  DataPtr d = MakeData(model.get());
  const Plant p(model.get());
  mj_forward(model.get(), d.get());
  const RollResult r = Roll(model.get(), d.get(), 10.5);
  const double delta = -p.contact(d.get(), 0).deflection()(2);  // compression under the ball's weight
  ASSERT_GT(delta, 0.0);
  const double creep = (R * r.angle - r.distance) / r.distance;
  std::printf("passive_rolling: creep %.3e of the distance, delta / R = %.3e\n", creep, delta / R);
  EXPECT_GT(creep, 1e-6) << "the exact rolling's no-creep would mean the option did nothing";
  EXPECT_LT(creep, delta / R);
}

TEST(SphereRolling, DistanceEqualsRadiusTimesAngleWithoutCreep) {
  const double R = 0.02;
  ModelPtr model = LoadModel(test::ModelPath("sphere_plane.xml"));
  DataPtr d = MakeData(model.get());
  const RollResult plugin = Roll(model.get(), d.get(), 10.5);
  ASSERT_GE(plugin.angle, 10.0 * 2.0 * M_PI);
  const double slip = plugin.distance - R * plugin.angle;
  const ContactView c = Plant(model.get()).contact(d.get(), 0);

  // MuJoCo's own contact: the same scene without its <extension> and <exclude> (condim 6, soft
  // contact).
  ModelPtr plain = test::LoadPlain(test::ModelPath("sphere_plane.xml"), true);
  DataPtr dp = MakeData(plain.get());
  mj_step(plain.get(), dp.get());  // settle onto MuJoCo's contact a little first
  const RollResult mujoco = Roll(plain.get(), dp.get(), 10.5);
  const double mujoco_slip = mujoco.distance - R * mujoco.angle;

  std::printf("%-28s %12s %12s %14s %12s\n", "contact", "angle (rad)", "distance (m)",
              "slip (m)", "slip/dist");
  std::printf("%-28s %12.6f %12.8f %14.3e %12.3e\n", "biomorph rolling spring", plugin.angle,
              plugin.distance, slip, slip / plugin.distance);
  std::printf("%-28s %12.6f %12.8f %14.3e %12.3e\n", "MuJoCo condim-6 soft contact",
              mujoco.angle, mujoco.distance, mujoco_slip, mujoco_slip / mujoco.distance);

  EXPECT_LT(std::abs(slip), 1e-6 * plugin.distance);
  EXPECT_GT(plugin.distance, 10.0 * 2.0 * M_PI * R * 0.999);
  // The roll stayed a roll about y: no tilt, no spin; the anchors followed the contact.
  EXPECT_LT(plugin.max_tilt, 1e-9);
  // The whole difference is the spring's present tangential deflection (the anchor on the plane
  // sits at R * angle): a steady offset, not creep. It balances the damping force of the
  // material velocity delta * w / 2 at the application point (the midpoint of the anchors lies
  // half the normal deflection delta above the sphere's anchor): |dx_t| = d_t w delta / (2 mu_t).
  EXPECT_NEAR(c.deflection()(0), slip, 1e-10);
  // The anchor on the sphere is its lowest point (C_o's normal exactly opposite the plane's):
  // eta is integrated with the velocities MuJoCo integrates the pose with (contact_plugin.h). A rate
  // lagging one step would leave both anchors R h w behind the true contact point.
  EXPECT_LT(c.deflection().segment<2>(3).norm(), 1e-9);
  EXPECT_LT(std::abs(c.deflection()(1)), 1e-12);
  const double w = d->qvel[4], delta = -c.deflection()(2);
  EXPECT_NEAR(std::abs(slip), 2.0 * w * delta / (2.0 * 1e4), 0.05 * std::abs(slip));
  EXPECT_NEAR(c.force()(2), 0.03 * 9.81, 1e-3);
  EXPECT_EQ(c.status(), ContactStatus::kOk);
}

}  // namespace
}  // namespace biomorph
