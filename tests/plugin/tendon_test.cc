// Tendon tension equals an independent computation from MuJoCo's own ten_length, and, for a
// tendon without preload, the force of a MuJoCo position actuator on the same tendon with a
// non-positive force range (kp = k_t, ctrl = L0 + q); a limited motor's displacement is its
// control clipped to the ctrlrange, unless MuJoCo's control clamping is disabled.
#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

TEST(PluginTendon, TensionMatchesMuJoCosLengthAndAPositionActuator) {
  ModelPtr model = LoadModel(test::TestModelPath("tendon_actuator.xml"));
  const mjModel* m = model.get();
  const Plant p(m);
  DataPtr d = MakeData(m);
  const TendonModel& t = *p.tendon(d.get(), 0).constants;
  ASSERT_EQ(t.config.preload, 0.0);
  const int reference = mj_name2id(m, mjOBJ_ACTUATOR, "reference");
  const int motor = t.config.motor;
  mj_forward(m, d.get());
  const double L0 = d->ten_length[t.config.tendon];  // rest_length=auto: the length at qpos0
  EXPECT_DOUBLE_EQ(t.law.rest_length, L0);
  int taut = 0, slack = 0;
  double max_tension = 0.0;
  for (int i = 0; i < 4000; ++i) {
    const double q = 0.004 * std::sin(2.0 * M_PI * 5.0 * d->time);  // the motor moves
    d->ctrl[motor] = q;
    d->ctrl[reference] = L0 + q;
    mj_step(m, d.get());
    mj_forward(m, d.get());  // outputs at the new state
    const double L = d->ten_length[t.config.tendon];
    const double expected = std::max(0.0, t.config.stiffness * (L - L0 - q));
    const TendonView view = p.tendon(d.get(), 0);
    EXPECT_NEAR(view.length(), L, 1e-15);
    EXPECT_NEAR(view.stretch(), L - L0 - q, 1e-15);
    EXPECT_NEAR(view.tension(), expected, 1e-12);
    // MuJoCo's position actuator: force = kp (ctrl - L), clamped to <= 0 (it can only pull).
    EXPECT_NEAR(view.tension(), -d->actuator_force[reference], 1e-9);
    (expected > 0.0 ? taut : slack)++;
    max_tension = std::max(max_tension, expected);
  }
  EXPECT_GT(taut, 100);  // both regimes were visited
  EXPECT_GT(slack, 100);
  EXPECT_GT(max_tension, 0.1);
}

TEST(PluginTendon, PreloadedTendonsOfTheHingeFollowTheirLengths) {
  ModelPtr model = LoadModel(test::ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  const Plant p(m);
  DataPtr d = MakeData(m);
  mj_forward(m, d.get());
  std::vector<double> L0;
  for (int j = 0; j < p.num_tendons(); ++j) L0.push_back(d->ten_length[p.tendon(d.get(), j).constants->config.tendon]);
  for (int i = 0; i < 2000; ++i) {
    const double q = 0.002 * std::sin(2.0 * M_PI * 3.0 * d->time);
    d->ctrl[p.tendon(d.get(), 0).constants->config.motor] = -q;
    d->ctrl[p.tendon(d.get(), 1).constants->config.motor] = q;
    mj_step(m, d.get());
    mj_forward(m, d.get());
    for (int j = 0; j < p.num_tendons(); ++j) {
      const TendonConfig& c = p.tendon(d.get(), j).constants->config;
      const double qj = d->ctrl[c.motor];
      const double elastic = c.stiffness * (d->ten_length[c.tendon] - L0[j] - qj) + c.preload;
      const double expected = std::max(0.0, elastic + c.damping * d->ten_velocity[c.tendon]);
      EXPECT_NEAR(p.tendon(d.get(), j).tension(), expected, 1e-12);
    }
  }
}

struct MotorCase {
  const char* sentence;
  double ctrl;          // m
  bool clamp_disabled;  // mjDSBL_CLAMPCTRL
  double q;             // the motor displacement the tension must follow (m)
};

TEST(PluginTendon, ALimitedMotorsDisplacementIsItsControlClippedToTheCtrlrange) {
  ModelPtr model = LoadModel(test::TestModelPath("tendon_actuator.xml"));
  mjModel* m = model.get();
  const Plant p(m);
  DataPtr d = MakeData(m);
  const TendonConfig& c = p.tendon(d.get(), 0).constants->config;
  m->actuator_ctrllimited[c.motor] = 1;
  m->actuator_ctrlrange[2 * c.motor] = -0.002;
  m->actuator_ctrlrange[2 * c.motor + 1] = 0.002;
  const MotorCase cases[] = {
      {"InsideTheRange", -0.001, false, -0.001},
      {"BelowTheRange", -0.01, false, -0.002},
      {"BelowTheRangeWithClampingDisabled", -0.01, true, -0.01},
  };
  for (const MotorCase& k : cases) {
    SCOPED_TRACE(k.sentence);
    m->opt.disableflags = k.clamp_disabled ? mjDSBL_CLAMPCTRL : 0;
    mj_resetData(m, d.get());
    d->ctrl[c.motor] = k.ctrl;
    mj_forward(m, d.get());  // at qpos0: L = L0, so the tension is -k_t q (the motor pulls in)
    const double L = d->ten_length[c.tendon];
    const double expected = std::max(0.0, c.stiffness * (L - p.tendon(d.get(), 0).constants->law.rest_length - k.q));
    EXPECT_GT(expected, 0.1);
    EXPECT_NEAR(p.tendon(d.get(), 0).tension(), expected, 1e-12);
    EXPECT_NEAR(p.tendon(d.get(), 0).stretch(), L - p.tendon(d.get(), 0).constants->law.rest_length - k.q, 1e-15);
  }
}

}  // namespace
}  // namespace biomorph
