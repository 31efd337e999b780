// The state in d->userdata: copy and reset, integration once per unit of simulated time,
// Euler and RK4 agreeing as the step shrinks, re-initialisation from a pose.
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/mujoco/state_layout.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::DataPtr;
using test::MakeData;
using test::ModelPath;

void DriveHinge(const mjModel* m, mjData* d) {
  const double q = 0.002 * std::sin(20.0 * d->time);
  d->ctrl[0] = -q;
  d->ctrl[1] = q;
  (void)m;
}

bool Identical(const mjModel* m, const mjData* a, const mjData* b) {
  return a->time == b->time &&
         std::memcmp(a->qpos, b->qpos, sizeof(mjtNum) * m->nq) == 0 &&
         std::memcmp(a->qvel, b->qvel, sizeof(mjtNum) * m->nv) == 0 &&
         std::memcmp(a->qfrc_passive, b->qfrc_passive, sizeof(mjtNum) * m->nv) == 0 &&
         std::memcmp(a->userdata, b->userdata, sizeof(mjtNum) * m->nuserdata) == 0;
}

TEST(PluginState, CopiesStayBitIdentical) {
  ModelPtr model = LoadModel(ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  DataPtr a = MakeData(m);
  for (int i = 0; i < 500; ++i) {
    DriveHinge(m, a.get());
    mj_step(m, a.get());
  }
  DataPtr b(mj_copyData(nullptr, m, a.get()));
  EXPECT_TRUE(Identical(m, a.get(), b.get()));
  for (int i = 0; i < 1500; ++i) {
    DriveHinge(m, a.get());
    mj_step(m, a.get());
    DriveHinge(m, b.get());
    mj_step(m, b.get());
  }
  EXPECT_TRUE(Identical(m, a.get(), b.get()));
  // The copy did carry the contact coordinates: they moved since the copy was made.
  EXPECT_GT(std::abs(a->userdata[layout::ContactOffset(0) + layout::kEta]), 0.0);
}

TEST(PluginState, ResetDataStartsAgainLikeFreshData) {
  ModelPtr model = LoadModel(ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  DataPtr a = MakeData(m);
  EXPECT_FALSE(StateInitialized(a.get()));
  for (int i = 0; i < 700; ++i) {
    DriveHinge(m, a.get());
    mj_step(m, a.get());
  }
  EXPECT_TRUE(StateInitialized(a.get()));
  mj_resetData(m, a.get());
  EXPECT_FALSE(StateInitialized(a.get()));
  DataPtr fresh = MakeData(m);
  for (int i = 0; i < 1000; ++i) {
    DriveHinge(m, a.get());
    mj_step(m, a.get());
    DriveHinge(m, fresh.get());
    mj_step(m, fresh.get());
  }
  EXPECT_TRUE(Identical(m, a.get(), fresh.get()));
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
  for (int i = 0; i < 300; ++i) {
    DriveHinge(m, d.get());
    mj_step(m, d.get());
  }
  mj_forward(m, d.get());
  DataPtr copy(mj_copyData(nullptr, m, d.get()));
  for (int k = 0; k < 3; ++k) mj_forward(m, d.get());
  const int s = layout::ContactOffset(0);
  EXPECT_EQ(std::memcmp(d->userdata + s + layout::kEta, copy->userdata + s + layout::kEta,
                        5 * sizeof(mjtNum)),
            0);
  EXPECT_EQ(d->userdata[layout::kHeaderTime], copy->userdata[layout::kHeaderTime]);
  EXPECT_LT(MaxDifference(d->userdata, copy->userdata, m->nuserdata), 1e-12);
  EXPECT_LT(MaxDifference(d->qfrc_passive, copy->qfrc_passive, m->nv), 1e-12);
  // A forward between steps does what the next step's forward would do: stepping with or
  // without an extra mj_forward gives the same trajectory (to MuJoCo's own round-off).
  DataPtr e(mj_copyData(nullptr, m, d.get()));
  for (int i = 0; i < 200; ++i) {
    DriveHinge(m, d.get());
    mj_step(m, d.get());
    mj_forward(m, d.get());
    DriveHinge(m, e.get());
    mj_step(m, e.get());
  }
  mj_forward(m, e.get());
  EXPECT_EQ(d->time, e->time);
  EXPECT_LT(MaxDifference(d->qpos, e->qpos, m->nq), 1e-12);
  EXPECT_LT(MaxDifference(d->userdata, e->userdata, m->nuserdata), 1e-9);
  EXPECT_GT(std::abs(d->userdata[s + layout::kEta] - copy->userdata[s + layout::kEta]), 1e-6);
}

TEST(PluginState, CoordinatesIntegrateOncePerUnitOfTime) {
  // Sphere rolling at constant speed (pose moved by hand with mj_integratePos): advancing the
  // clock by dt in several forwards at intermediate times, each repeated, moves the anchor by the
  // same amount as one forward over dt.
  ModelPtr model = LoadModel(ModelPath("sphere_plane.xml"));
  const mjModel* m = model.get();
  const PluginInstance& p = *FindInstance(m);
  DataPtr a = MakeData(m), b = MakeData(m);
  for (mjData* d : {a.get(), b.get()}) {
    d->qvel[0] = 0.02 * 10.0;  // rolling without slip: v = R w
    d->qvel[4] = 10.0;
    mj_forward(m, d);
  }
  auto advance = [m](mjData* d, double dt) {
    mj_integratePos(m, d->qpos, d->qvel, dt);
    d->time += dt;
    mj_forward(m, d);
  };
  advance(a.get(), 0.01);
  for (int k = 1; k <= 4; ++k) {
    advance(b.get(), 0.0025);
    mj_forward(m, b.get());  // same time again: no integration
  }
  const double ua = GetContact(p, a.get(), 0).eta()(0), ub = GetContact(p, b.get(), 0).eta()(0);
  EXPECT_NEAR(ua, 0.02 * 10.0 * 0.01, 1e-12);  // R w dt along the plane
  EXPECT_NEAR(ua, ub, 1e-14);
  EXPECT_LT(GetContact(p, a.get(), 0).deflection().norm(), 1e-6);  // the anchors followed
  // Rewinding the clock re-stamps without integrating.
  const double before = GetContact(p, a.get(), 0).eta()(0);
  a->time = 0.001;
  mj_forward(m, a.get());
  EXPECT_EQ(GetContact(p, a.get(), 0).eta()(0), before);
  EXPECT_EQ(a->userdata[layout::kHeaderTime], 0.001);
  advance(a.get(), 0.001);
  EXPECT_NEAR(GetContact(p, a.get(), 0).eta()(0) - before, 0.02 * 10.0 * 0.001, 1e-12);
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
  const PluginInstance& p = *FindInstance(m);
  const ContactView c = GetContact(p, d.get(), 0);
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
                                Distance(euler, rk4, static_cast<int>(euler.size()) - 5,
                                         static_cast<int>(euler.size())));
    gaps.push_back(gap);
    std::printf("h = %.2e  max |Euler - RK4| = %.3e\n", h, gap);
  }
  EXPECT_GT(gaps[0], 0.0);
  EXPECT_LT(gaps[1], 0.7 * gaps[0]);  // first order: about halves with the step
  EXPECT_LT(gaps[2], 0.7 * gaps[1]);
  EXPECT_LT(gaps[2], 2e-4);
}

TEST(PluginState, InitializeContactsFromTheCurrentPose) {
  ModelPtr model = LoadModel(ModelPath("sphere_plane.xml"));
  const mjModel* m = model.get();
  const PluginInstance& p = *FindInstance(m);
  DataPtr d = MakeData(m);
  d->qpos[0] = 0.1;  // moved along the floor, away from qpos0
  d->qpos[1] = -0.05;
  InitializeContacts(m, d.get());
  EXPECT_TRUE(StateInitialized(d.get()));
  mj_forward(m, d.get());
  const ContactView c = GetContact(p, d.get(), 0);
  EXPECT_NEAR(c.eta()(0), 0.1, 1e-12);
  EXPECT_NEAR(c.eta()(1), -0.05, 1e-12);
  EXPECT_LT(c.deflection().norm(), 1e-12);
  // Without re-initialisation the spring would pull the ball back to qpos0's contact point.
  DataPtr stale = MakeData(m);
  stale->qpos[0] = 0.1;
  mj_forward(m, stale.get());
  EXPECT_NEAR(GetContact(p, stale.get(), 0).deflection()(0), 0.1, 1e-9);
  // A pose where the bodies do not touch is an error naming the contact.
  d->qpos[2] = 0.05;
  EXPECT_THROW(InitializeContacts(m, d.get()), ConfigError);
}

}  // namespace
}  // namespace biomorph
