// No heap allocation per step: this executable counts every malloc / calloc / realloc of the
// process (tests/malloc_counter.h) while it steps models with the plugins, under Euler, implicitfast
// (both with the springs' implicit step, the default) and RK4 (explicit springs), and the hand with
// integration=explicit,
// with every contact option (hinge, rolling, point, unilateral and open, slip, passive_rolling, a body on
// a joint, a chart switch of the atlas) and motor-driven tendons, and reads the outputs through the plant's views.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "tests/malloc_counter.h"
#include "plugin/mujoco/implicit_integration.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

#ifndef BIOMORPH_NO_MALLOC_HOOK

// Allocations while stepping `path` 500 times after a first step (toss: an upward velocity given
// to the last free body after it, to open a unilateral contact; roll: sphere_plane.xml's ball set
// rolling at that rate about the world x axis, across its chart's poles: the atlas switches).
long CountAllocationsWhileStepping(const std::string& path, int integrator, double toss = 0.0, double roll = 0.0) {
  ModelPtr model = LoadModel(path);
  mjModel* m = model.get();
  m->opt.integrator = integrator;
  // RK4 keeps the springs explicit (plugin/README.md, "Integration"): the hand at its implicit
  // 2 ms would diverge, so RK4 steps it at the explicit springs' 2e-4 s.
  if (integrator == mjINT_RK4) m->opt.timestep = std::min(m->opt.timestep, 2e-4);
  const Plant plant(m);
  DataPtr d = MakeData(m);
  mj_step(m, d.get());  // the first evaluation seats the anchors
  d->qvel[m->nv - 4] += toss;
  d->qvel[1] -= 0.02 * roll;
  d->qvel[3] += roll;
  double sink = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (int i = 0; i < 500; ++i) {
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 1e-3 * std::sin(1e-2 * i + a);
    mj_step(m, d.get());
    for (int k = 0; k < plant.num_contacts(); ++k) sink += plant.contact(d.get(), k).force()(2);
    for (int j = 0; j < plant.num_tendons(); ++j) sink += plant.tendon(d.get(), j).tension();
    sink += plant.PotentialEnergy(d.get());
  }
  g_counting = false;
  EXPECT_TRUE(std::isfinite(sink));
  return g_allocations.load();
}

struct AllocationCase {
  const char* sentence;
  std::string path;
  double toss = 0.0;
  double roll = 0.0;
};

std::string BouncingBall(const std::string& file, const std::string& configs) {
  return test::WriteModel(file, test::Substitute(test::ReadFile(test::TestModelPath("bouncing_ball.xml")), "@SLIP@", configs));
}

std::string HandWithIntegration(const std::string& integration) {
  int edited = 0;
  const std::string xml = test::WithConfigOnEveryInstance(test::ReadFile(test::ModelPath("hand3.xml")), "biomorph.contact",
                                                          "integration", integration, &edited);
  EXPECT_GT(edited, 0);
  // Explicit springs hold the hand at 2e-4 s, not at its implicit 2 ms.
  return test::WriteModel("alloc_hand_" + integration + ".xml",
                          integration == "explicit" ? test::Substitute(xml, "timestep=\"0.002\"", "timestep=\"0.0002\"") : xml);
}

std::vector<AllocationCase> Cases() {
  int edited = 0;
  std::vector<AllocationCase> cases = {
      {"AHingeAndMotorDrivenTendons", test::ModelPath("rolling_hinge.xml")},
      {"ASaddleHeldByTendons", test::ModelPath("saddle_joint.xml")},
      {"ABallRollingOnAPlane", test::ModelPath("sphere_plane.xml")},
      {"AnEllipsoidRocking", test::ModelPath("ellipsoid_plane.xml")},
      {"ABodyOnAJoint", test::TestModelPath("pendulum_contact.xml")},
      {"TheHand", test::ModelPath("hand3.xml")},
      {"AnOpenUnilateralContact", BouncingBall("alloc_unilateral.xml", ""), 0.3},
      {"AnOpenUnilateralContactThatSlips",
       BouncingBall("alloc_slip.xml", "<config key=\"slip\" value=\"true\"/><config key=\"friction\" value=\"0.3\"/>"),
       0.3},
      {"ASlippingContact",
       BouncingBall("alloc_slipping.xml", "<config key=\"slip\" value=\"true\"/><config key=\"friction\" value=\"0\"/>")},
      {"PassiveRolling",
       test::WithKeyOnEveryContact("saddle_joint.xml", "passive_rolling", "true", "alloc_passive.xml", &edited)},
      {"APointContact",
       test::WriteModel("alloc_point.xml",
                        test::Substitute(test::Substitute(test::ReadFile(test::ModelPath("sphere_plane.xml")),
                                                          "value=\"1e4,0.1\"/>", "value=\"1e4,0\"/><config key=\"type\" value=\"point\"/>"),
                                         "value=\"2,2e-4\"", "value=\"2,0\""))},
      {"ABallRollingOverItsChartsPoles", test::ModelPath("sphere_plane.xml"), 0.0, 40.0},
      {"TheHandWithExplicitSprings", HandWithIntegration("explicit")},
      // backward_euler: the contacts' deflection rates and the motors' moves in the constant.
      {"TheHandUnderBackwardEuler", HandWithIntegration("backward_euler")},
      {"ASlippingContactUnderBackwardEuler",
       BouncingBall("alloc_slipping_be.xml", "<config key=\"slip\" value=\"true\"/><config key=\"friction\" value=\"0\"/>"
                                             "<config key=\"integration\" value=\"backward_euler\"/>")},
      {"PassiveRollingOnTheHinge",
       test::WithKeyOnEveryContact("rolling_hinge.xml", "passive_rolling", "true", "alloc_passive_hinge.xml", &edited)},
  };
  return cases;
}

TEST(PluginAllocation, NoAllocationWhileSteppingWithEuler) {
  for (const AllocationCase& c : Cases()) {
    EXPECT_EQ(CountAllocationsWhileStepping(c.path, mjINT_EULER, c.toss, c.roll), 0) << c.sentence;
  }
}

TEST(PluginAllocation, NoAllocationWhileSteppingWithImplicitfast) {
  for (const AllocationCase& c : Cases()) {
    EXPECT_EQ(CountAllocationsWhileStepping(c.path, mjINT_IMPLICITFAST, c.toss), 0) << c.sentence;
  }
}

// The Euler cases step the implicit system (the default), the explicit hand does not.
TEST(PluginAllocation, TheCasesReachTheImplicitStep) {
  for (const AllocationCase& c : Cases()) {
    ModelPtr model = LoadModel(c.path);
    DataPtr d = MakeData(model.get());
    mj_step(model.get(), d.get());
    const ImplicitIntegrator* integrator = FindImplicitIntegrator(model.get(), d.get());
    if (std::string(c.sentence) == "TheHandWithExplicitSprings") {
      EXPECT_EQ(integrator, nullptr);
    } else {
      ASSERT_NE(integrator, nullptr) << c.sentence;
      EXPECT_GT(integrator->system().dofs(), 0) << c.sentence;
    }
  }
}

TEST(PluginAllocation, NoAllocationWhileSteppingWithRk4) {
  for (const AllocationCase& c : Cases()) {
    EXPECT_EQ(CountAllocationsWhileStepping(c.path, mjINT_RK4, c.toss, c.roll), 0) << c.sentence;
  }
}

// The cases do reach the options they are named after.
TEST(PluginAllocation, TheOptionCasesReachTheirOptions) {
  ModelPtr model = LoadModel(BouncingBall("alloc_check_slip.xml",
                                          "<config key=\"slip\" value=\"true\"/><config key=\"friction\" value=\"0\"/>"));
  const mjModel* m = model.get();
  const Plant plant(m);
  DataPtr d = MakeData(m);
  d->qvel[0] = 0.1;  // sliding on a frictionless contact
  bool slipped = false, separated = false;
  for (int i = 0; i < 100; ++i) {
    mj_step(m, d.get());
    slipped = slipped || plant.contact(d.get(), 0).slipping();
  }
  d->qvel[m->nv - 4] += 0.3;
  for (int i = 0; i < 500; ++i) {
    mj_step(m, d.get());
    separated = separated || plant.contact(d.get(), 0).separated();
  }
  EXPECT_TRUE(slipped);
  EXPECT_TRUE(separated);
  // The rolling ball's contact point changes charts.
  ModelPtr ball = LoadModel(test::ModelPath("sphere_plane.xml"));
  const Plant ball_plant(ball.get());
  DataPtr e = MakeData(ball.get());
  mj_step(ball.get(), e.get());
  e->qvel[1] -= 0.02 * 40.0;
  e->qvel[3] += 40.0;
  int switches = 0;
  for (int i = 0, chart = ball_plant.contact(e.get(), 0).chart(1); i < 500; ++i) {
    mj_step(ball.get(), e.get());
    switches += ball_plant.contact(e.get(), 0).chart(1) != chart;
    chart = ball_plant.contact(e.get(), 0).chart(1);
    EXPECT_EQ(ball_plant.contact(e.get(), 0).status(), ContactStatus::kOk);
  }
  EXPECT_GE(switches, 1);
}

// The counter itself sees allocations (so a zero above means something), also MuJoCo's and the
// plugins' (mj_makeData builds the instances).
TEST(PluginAllocation, TheCounterSeesAllocations) {
  ModelPtr model = LoadModel(test::ModelPath("sphere_plane.xml"));
  g_allocations = 0;
  g_counting = true;
  mjData* d = mj_makeData(model.get());
  g_counting = false;
  EXPECT_GE(g_allocations.load(), 2);
  mj_deleteData(d);
}

#else
TEST(PluginAllocation, SkippedUnderASanitizer) { GTEST_SKIP() << "malloc is the sanitizer's"; }
#endif

}  // namespace
}  // namespace biomorph
