// The contacts' state in d->plugin_state, as MuJoCo handles it: mj_copyData, mj_getState /
// mj_setState(mjSTATE_FULLPHYSICS), mj_resetData and mj_resetDataKeyframe give bitwise the same
// continuations; the anchors are seated at the pose of a reset (a keyframe's springs are relaxed);
// the coordinates are committed once per completed step, along the pose change (a repeated
// mj_forward, RK4's stages evaluate without committing); Euler and RK4 agree as the step shrinks;
// ReseatContacts for a pose set by hand.
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/mujoco/contact_state.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::ModelPath;
using test::SameBits;

namespace cs = contact_state;

void DriveHinge(mjData* d) {
  const double q = 0.002 * std::sin(20.0 * d->time);
  d->ctrl[0] = -q;
  d->ctrl[1] = q;
}

void StepHinge(const mjModel* m, mjData* d, int steps) {
  for (int i = 0; i < steps; ++i) {
    DriveHinge(d);
    mj_step(m, d);
  }
}

// Bitwise equality of what the next steps depend on and of the last step's passive forces.
::testing::AssertionResult Identical(const mjModel* m, const mjData* a, const mjData* b) {
  if (a->time != b->time) return ::testing::AssertionFailure() << "time " << a->time << " vs " << b->time;
  if (!SameBits(a->qpos, b->qpos, m->nq)) return ::testing::AssertionFailure() << "qpos differs";
  if (!SameBits(a->qvel, b->qvel, m->nv)) return ::testing::AssertionFailure() << "qvel differs";
  if (!SameBits(a->qfrc_passive, b->qfrc_passive, m->nv)) return ::testing::AssertionFailure() << "qfrc_passive differs";
  if (!SameBits(a->plugin_state, b->plugin_state, m->npluginstate)) {
    return ::testing::AssertionFailure() << "plugin_state differs";
  }
  return ::testing::AssertionSuccess();
}

TEST(PluginState, CopyDataContinuesBitwiseTheSame) {
  ModelPtr model = LoadModel(ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  DataPtr a = MakeData(m);
  StepHinge(m, a.get(), 500);
  DataPtr b(mj_copyData(nullptr, m, a.get()));  // into a new mjData
  DataPtr c = MakeData(m);
  mj_copyData(c.get(), m, a.get());  // into an existing one
  EXPECT_TRUE(Identical(m, a.get(), b.get()));
  EXPECT_TRUE(Identical(m, a.get(), c.get()));
  for (mjData* d : {a.get(), b.get(), c.get()}) StepHinge(m, d, 1500);
  EXPECT_TRUE(Identical(m, a.get(), b.get()));
  EXPECT_TRUE(Identical(m, a.get(), c.get()));
  // The copy did carry the contact coordinates: they have moved from their initial values.
  const Plant plant(m);
  EXPECT_NE(plant.contact(a.get(), 0).coordinates().alpha_f, plant.contact(a.get(), 0).constants->eta0.alpha_f);
}

TEST(PluginState, GetStateAndSetStateOfFullPhysicsContinueBitwiseTheSame) {
  ModelPtr model = LoadModel(ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  DataPtr a = MakeData(m);
  StepHinge(m, a.get(), 700);
  const int size = mj_stateSize(m, mjSTATE_FULLPHYSICS);
  std::vector<mjtNum> state(size);
  mj_getState(m, a.get(), state.data(), mjSTATE_FULLPHYSICS);
  DataPtr b = MakeData(m);
  StepHinge(m, b.get(), 123);  // b is elsewhere; setState brings it back
  mj_setState(m, b.get(), state.data(), mjSTATE_FULLPHYSICS);
  // Without the plugin's state the continuation differs (the anchors are seated anew): the
  // comparison below can fail.
  DataPtr without = MakeData(m);
  const int partial = mjSTATE_FULLPHYSICS & ~mjSTATE_PLUGIN;
  std::vector<mjtNum> state_without(mj_stateSize(m, partial));
  mj_getState(m, a.get(), state_without.data(), partial);
  mj_setState(m, without.get(), state_without.data(), partial);

  for (mjData* d : {a.get(), b.get(), without.get()}) StepHinge(m, d, 1300);
  EXPECT_TRUE(Identical(m, a.get(), b.get()));
  EXPECT_FALSE(SameBits(a->qpos, without->qpos, m->nq));
  // And the state read back is the state of a.
  std::vector<mjtNum> again(size), from_b(size);
  mj_getState(m, a.get(), again.data(), mjSTATE_FULLPHYSICS);
  mj_getState(m, b.get(), from_b.data(), mjSTATE_FULLPHYSICS);
  EXPECT_TRUE(SameBits(again.data(), from_b.data(), size));
}

TEST(PluginState, ResetDataStartsAgainLikeFreshData) {
  ModelPtr model = LoadModel(ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr a = MakeData(m);
  EXPECT_EQ(plant.contact(a.get(), 0).state[cs::kSeated], 0.0);
  StepHinge(m, a.get(), 700);
  EXPECT_EQ(plant.contact(a.get(), 0).state[cs::kSeated], 1.0);
  mj_resetData(m, a.get());
  EXPECT_EQ(plant.contact(a.get(), 0).state[cs::kSeated], 0.0);
  DataPtr fresh = MakeData(m);
  EXPECT_TRUE(SameBits(a->plugin_state, fresh->plugin_state, m->npluginstate));
  StepHinge(m, a.get(), 1000);
  StepHinge(m, fresh.get(), 1000);
  EXPECT_TRUE(Identical(m, a.get(), fresh.get()));
}

// sphere_plane.xml with keyframes: the ball moved along the floor and turned, rolling; and the
// ball lifted off the floor.
std::string SphereWithKeyframes() {
  const std::string xml = test::ReadFile(ModelPath("sphere_plane.xml"));
  // qpos: x y z, the quaternion (w x y z) of a 0.7 rad turn about z. qvel: rolling along x at
  // 0.1 m/s, i.e. 5 rad/s about the world's y axis, given in the (turned) body frame.
  const std::string key =
      "<keyframe><key name=\"moved\" time=\"0.25\" qpos=\"0.1 -0.05 0.02 " + std::to_string(std::cos(0.35)) +
      " 0 0 " + std::to_string(std::sin(0.35)) + "\" qvel=\"0.1 0 0 " + std::to_string(5 * std::sin(0.7)) + " " +
      std::to_string(5 * std::cos(0.7)) + " 0\"/><key name=\"lifted\" qpos=\"0 0 0.05 1 0 0 0\"/></keyframe>";
  return test::Substitute(xml, "</mujoco>", key + "</mujoco>");
}

TEST(PluginState, ResetDataKeyframeSeatsTheAnchorsAtTheKeyframePose) {
  ModelPtr model = LoadModel(test::WriteModel("sphere_keyframes.xml", SphereWithKeyframes()));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr d = MakeData(m);
  for (int i = 0; i < 300; ++i) mj_step(m, d.get());
  mj_resetDataKeyframe(m, d.get(), 0);
  EXPECT_EQ(d->time, 0.25);
  mj_forward(m, d.get());
  const ContactView c = plant.contact(d.get(), 0);
  EXPECT_EQ(c.status(), ContactStatus::kOk);
  // The plane's anchor under the ball, the spring relaxed.
  EXPECT_NEAR(c.eta()(0), 0.1, 1e-12);
  EXPECT_NEAR(c.eta()(1), -0.05, 1e-12);
  EXPECT_LT(c.deflection().norm(), 1e-12);
  EXPECT_EQ(c.state[cs::kStamp], 0.25);
  // The same as a reset with the keyframe's values set by hand.
  DataPtr e = MakeData(m);
  mj_resetData(m, e.get());
  e->time = m->key_time[0];
  mju_copy(e->qpos, m->key_qpos, m->nq);
  mju_copy(e->qvel, m->key_qvel, m->nv);
  for (int i = 0; i < 2000; ++i) {
    mj_step(m, d.get());
    mj_step(m, e.get());
  }
  EXPECT_TRUE(Identical(m, d.get(), e.get()));
  // It rolled on from there: the anchor followed the ball.
  mj_forward(m, d.get());
  EXPECT_GT(plant.contact(d.get(), 0).eta()(0), 0.1 + 0.01);
  EXPECT_NEAR(plant.contact(d.get(), 0).eta()(0), d->qpos[0], 1e-5);
}

TEST(PluginState, AKeyframeWithoutAClosedContactKeepsTheInitialCoordinatesAndSaysSo) {
  ModelPtr model = LoadModel(test::WriteModel("sphere_keyframes.xml", SphereWithKeyframes()));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr d = MakeData(m);
  mj_resetDataKeyframe(m, d.get(), 1);  // 30 mm above the floor
  mj_forward(m, d.get());
  const ContactView c = plant.contact(d.get(), 0);
  EXPECT_EQ(c.status(), ContactStatus::kNotSeated);
  EXPECT_EQ(c.coordinates().alpha_f, c.constants->eta0.alpha_f);
  EXPECT_EQ(c.coordinates().alpha_o, c.constants->eta0.alpha_o);
  // The spring (bilateral) pulls the ball down.
  EXPECT_LT(c.normal_force(), 0.0);
}

double MaxDifference(const mjtNum* a, const mjtNum* b, int n) {
  double d = 0.0;
  for (int i = 0; i < n; ++i) d = std::max(d, std::abs(a[i] - b[i]));
  return d;
}

TEST(PluginState, ForwardAtTheSameTimeIsIdempotent) {
  // (MuJoCo's own mj_forward renormalises the free joints' quaternions in qpos, which moves
  // their last bits; the plugin's coordinates must not move at all.)
  ModelPtr model = LoadModel(ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  StepHinge(m, d.get(), 300);
  mj_forward(m, d.get());
  DataPtr copy(mj_copyData(nullptr, m, d.get()));
  for (int k = 0; k < 3; ++k) mj_forward(m, d.get());
  EXPECT_TRUE(SameBits(d->plugin_state + cs::kEta, copy->plugin_state + cs::kEta, 5));
  EXPECT_EQ(d->plugin_state[cs::kStamp], copy->plugin_state[cs::kStamp]);
  EXPECT_LT(MaxDifference(d->plugin_state, copy->plugin_state, m->npluginstate), 1e-12);
  EXPECT_LT(MaxDifference(d->qfrc_passive, copy->qfrc_passive, m->nv), 1e-12);
  // A forward between steps does what the next step's forward would do: stepping with or
  // without an extra mj_forward gives the same trajectory (to MuJoCo's own round-off).
  DataPtr e(mj_copyData(nullptr, m, d.get()));
  for (int i = 0; i < 200; ++i) {
    DriveHinge(d.get());
    mj_step(m, d.get());
    mj_forward(m, d.get());
    DriveHinge(e.get());
    mj_step(m, e.get());
  }
  mj_forward(m, e.get());
  EXPECT_EQ(d->time, e->time);
  EXPECT_LT(MaxDifference(d->qpos, e->qpos, m->nq), 1e-12);
  EXPECT_LT(MaxDifference(d->plugin_state, e->plugin_state, m->npluginstate), 1e-9);
  EXPECT_GT(std::abs(d->plugin_state[cs::kEta] - copy->plugin_state[cs::kEta]), 1e-6);
}

TEST(PluginState, CoordinatesAreCommittedOncePerStepAlongThePoseChange) {
  // Sphere rolling at constant speed, its pose moved by hand (mj_integratePos) and evaluated with
  // mj_forward: no step was completed, so the state keeps the coordinates of the last committed
  // pose while each evaluation carries them to its own pose (the anchors follow); moving there in
  // one piece or in four, each forwarded twice, gives the same evaluation. The next completed step
  // commits them, along the whole displacement since the committed pose (one screw here, rolled
  // exactly: R w t along the plane).
  ModelPtr model = LoadModel(ModelPath("sphere_plane.xml"));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr a = MakeData(m), b = MakeData(m);
  for (mjData* d : {a.get(), b.get()}) {
    d->qvel[0] = 0.02 * 10.0;  // rolling without slip: v = R w
    d->qvel[4] = 10.0;
    mj_forward(m, d);  // seats (and commits) at the initial pose
  }
  const double x0 = a->qpos[0];
  const Vec5 committed = plant.contact(a.get(), 0).eta();
  auto move = [m](mjData* d, double dt) {
    mj_integratePos(m, d->qpos, d->qvel, dt);
    d->time += dt;
    mj_forward(m, d);
  };
  move(a.get(), 0.01);
  for (int k = 1; k <= 4; ++k) {
    move(b.get(), 0.0025);
    mj_forward(m, b.get());
  }
  for (mjData* d : {a.get(), b.get()}) {
    const ContactView c = plant.contact(d, 0);
    EXPECT_TRUE(c.eta() == committed);               // nothing committed without a step
    EXPECT_NEAR(c.origin().x(), d->qpos[0], 1e-9);   // the evaluated anchors under the ball
    EXPECT_LT(c.deflection().norm(), 1e-9);
  }
  EXPECT_LT((plant.contact(a.get(), 0).origin() - plant.contact(b.get(), 0).origin()).norm(), 1e-15);
  // A step completes: its own forward evaluates (without committing) at the moved pose, its end
  // marks the step, and the next evaluation commits at the new pose.
  mj_step(m, a.get());
  EXPECT_TRUE(plant.contact(a.get(), 0).eta() == committed);
  mj_forward(m, a.get());
  const double travelled = a->qpos[0] - x0;
  EXPECT_NEAR(plant.contact(a.get(), 0).eta()(0) - committed(0), travelled, 1e-7);
  EXPECT_EQ(plant.contact(a.get(), 0).state[cs::kStamp], a->time);
  // Rewinding the clock changes nothing: the coordinates follow the pose, not the time.
  const Vec5 before = plant.contact(a.get(), 0).eta();
  const Vec3 origin = plant.contact(a.get(), 0).origin();
  a->time = 0.001;
  mj_forward(m, a.get());
  EXPECT_TRUE(plant.contact(a.get(), 0).eta() == before);
  EXPECT_LT((plant.contact(a.get(), 0).origin() - origin).norm(), 1e-15);
}

// Under RK4 (four evaluations per step, at t, t + h/2 twice and t + h) a ball rolling freely at
// v = R w for 0.1 s carries the plane's anchor exactly as far as its centre travels: committed
// once per step, not once per stage.
TEST(PluginState, UnderRk4TheCoordinatesAreCommittedOncePerStep) {
  ModelPtr model = LoadModel(ModelPath("sphere_plane.xml"));
  mjModel* m = model.get();
  m->opt.integrator = mjINT_RK4;
  const Plant plant(m);
  DataPtr d = MakeData(m);
  d->qvel[0] = 0.02 * 10.0;
  d->qvel[4] = 10.0;
  mj_forward(m, d.get());
  const double x0 = d->qpos[0];
  for (int i = 0; i < 1000; ++i) mj_step(m, d.get());
  mj_forward(m, d.get());
  const ContactView c = plant.contact(d.get(), 0);
  const double travelled = d->qpos[0] - x0;
  EXPECT_NEAR(travelled, 0.02, 2e-4);  // it rolled R w t (gravity pushes it into the floor a little)
  EXPECT_NEAR(c.eta()(0), travelled, 1e-6);  // twice that if the stages each integrated
  EXPECT_LT(c.deflection().head<2>().norm(), 1e-6);
}

// Final state of the rocking ellipsoid after `duration` with a given integrator and step.
std::vector<double> EllipsoidFinal(int integrator, double h, double duration) {
  ModelPtr model = LoadModel(ModelPath("ellipsoid_plane.xml"));
  mjModel* m = model.get();
  m->opt.integrator = integrator;
  m->opt.timestep = h;
  DataPtr d = MakeData(m);
  const int n = static_cast<int>(std::lround(duration / h));
  for (int i = 0; i < n; ++i) mj_step(m, d.get());
  std::vector<double> x(d->qpos, d->qpos + m->nq);
  x.insert(x.end(), d->qvel, d->qvel + m->nv);
  const ContactView c = Plant(m).contact(d.get(), 0);
  for (int i = 0; i < 5; ++i) x.push_back(c.eta()(i));
  return x;
}

double Distance(const std::vector<double>& a, const std::vector<double>& b, int from, int to) {
  double s = 0.0;
  for (int i = from; i < to; ++i) s = std::max(s, std::abs(a[i] - b[i]));
  return s;
}

TEST(PluginState, Rk4AndEulerConvergeToEachOther) {
  const double duration = 0.05;
  std::vector<double> gaps;
  for (double h : {1e-4, 5e-5, 2.5e-5}) {
    const auto euler = EllipsoidFinal(mjINT_EULER, h, duration);
    const auto rk4 = EllipsoidFinal(mjINT_RK4, h, duration);
    // Positions (7) and contact coordinates (last 5).
    const double gap = std::max(Distance(euler, rk4, 0, 7),
                                Distance(euler, rk4, static_cast<int>(euler.size()) - 5, static_cast<int>(euler.size())));
    gaps.push_back(gap);
    std::printf("h = %.2e  max |Euler - RK4| = %.3e\n", h, gap);
  }
  EXPECT_GT(gaps[0], 0.0);
  EXPECT_LT(gaps[1], 0.7 * gaps[0]);  // first order: about halves with the step
  EXPECT_LT(gaps[2], 0.7 * gaps[1]);
  EXPECT_LT(gaps[2], 2e-4);
}

TEST(PluginState, ReseatContactsSeatsTheAnchorsAtAPoseSetByHand) {
  ModelPtr model = LoadModel(ModelPath("sphere_plane.xml"));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr d = MakeData(m), stale = MakeData(m);
  for (mjData* data : {d.get(), stale.get()}) {
    for (int i = 0; i < 100; ++i) mj_step(m, data);  // seated at qpos0, settled a little
    data->qpos[0] = 0.1;                              // moved along the floor by hand
    data->qpos[1] = -0.05;
    mju_zero(data->qvel, m->nv);
  }
  ReseatContacts(m, d.get());
  EXPECT_EQ(plant.contact(d.get(), 0).state[cs::kSeated], 0.0);
  mj_forward(m, d.get());
  const ContactView c = plant.contact(d.get(), 0);
  EXPECT_NEAR(c.eta()(0), 0.1, 1e-12);
  EXPECT_NEAR(c.eta()(1), -0.05, 1e-12);
  EXPECT_LT(c.deflection().head<2>().norm(), 1e-12);
  // Without reseating, the spring pulls the ball back to where its anchors were.
  mj_forward(m, stale.get());
  EXPECT_NEAR(plant.contact(stale.get(), 0).deflection()(0), 0.1, 1e-4);
  // A pose where the bodies do not touch: the anchors stay at eta0, and the status says so.
  d->qpos[2] = 0.05;
  ReseatContacts(m, d.get());
  mj_forward(m, d.get());
  EXPECT_EQ(plant.contact(d.get(), 0).status(), ContactStatus::kNotSeated);
}

}  // namespace
}  // namespace biomorph
