// The implicit step's assembly and factor (PrepareImplicitStep, plugin/mujoco/implicit_integration.h)
// may run apart from mj_step2, on another thread, between the two halves of the step: the step is
// then bitwise the one mj_step2 takes alone, whatever the motors do between the halves, and a copy
// made before or after the preparation finishes it alike.
#include <cmath>
#include <ostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/mujoco/implicit_integration.h"
#include "plugin/mujoco/plant.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::ModelPath;

struct PrepareCase {
  const char* sentence;
  const char* integration;  // the model's `integration` (on its first contact instance)
};

// gtest prints a parameter in test listings (and so in ctest's names): its sentence, not bytes.
void PrintTo(const PrepareCase& c, std::ostream* os) { *os << c.sentence; }

class PreparedStep : public ::testing::TestWithParam<PrepareCase> {};

ModelPtr HandWith(const char* integration) {
  std::string xml = test::ReadFile(ModelPath("hand3.xml"));
  const std::string open = "<instance name=\"f1_mcp\">";
  xml.insert(xml.find(open) + open.size(), std::string("<config key=\"integration\" value=\"") + integration + "\"/>");
  return LoadModel(test::WriteModel(std::string("hand_prepare_") + integration + ".xml", xml));
}

// The motors' commands of step i (each motor its own phase), written between the halves.
void Drive(const mjModel* m, mjData* d, int i) {
  for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 2e-3 * std::sin(0.2 * i + a);
}

TEST_P(PreparedStep, OnAnotherThreadBetweenTheHalvesTheStepIsBitwiseMjStep2sOwn) {
  ModelPtr model = HandWith(GetParam().integration);
  const mjModel* m = model.get();
  DataPtr prepared = MakeData(m), plain = MakeData(m);
  const ImplicitIntegrator* integrator = FindImplicitIntegrator(m, static_cast<const mjData*>(prepared.get()));
  ASSERT_NE(integrator, nullptr);
  for (int i = 0; i < 40; ++i) {
    mj_step1(m, prepared.get());
    ASSERT_TRUE(integrator->pending()) << "step " << i;
    std::thread worker([&] { PrepareImplicitStep(m, prepared.get()); });
    worker.join();
    ASSERT_FALSE(integrator->pending()) << "step " << i;
    PrepareImplicitStep(m, prepared.get());  // a second call finds nothing to do
    // The commands change after the preparation: it must not have read them.
    Drive(m, prepared.get(), i);
    mj_step2(m, prepared.get());

    mj_step1(m, plain.get());
    Drive(m, plain.get(), i);
    mj_step2(m, plain.get());
    for (int k = 0; k < m->nq; ++k) ASSERT_EQ(prepared->qpos[k], plain->qpos[k]) << "step " << i << " qpos " << k;
    for (int k = 0; k < m->nv; ++k) ASSERT_EQ(prepared->qvel[k], plain->qvel[k]) << "step " << i << " qvel " << k;
  }
  EXPECT_FALSE(integrator->pending()) << "mj_step2 consumed the last latch";
}

TEST_P(PreparedStep, ACopyMadeBeforeOrAfterThePreparationFinishesTheStepLikeTheOriginal) {
  ModelPtr model = HandWith(GetParam().integration);
  const mjModel* m = model.get();
  DataPtr d = MakeData(m), before = MakeData(m), after = MakeData(m);
  for (int i = 0; i < 20; ++i) {
    Drive(m, d.get(), i);
    mj_step(m, d.get());
  }
  mj_step1(m, d.get());
  Drive(m, d.get(), 20);
  // `before` and `after` never evaluated a state of their own: their instances' linearizations are
  // not d's, so a copy that assembled from them would step differently.
  mj_copyData(before.get(), m, d.get());
  PrepareImplicitStep(m, d.get());
  mj_copyData(after.get(), m, d.get());
  for (mjData* x : {d.get(), before.get(), after.get()}) mj_step2(m, x);
  for (const mjData* x : {before.get(), after.get()}) {
    const char* which = x == before.get() ? "before" : "after";
    for (int k = 0; k < m->nq; ++k) EXPECT_EQ(x->qpos[k], d->qpos[k]) << which << " qpos " << k;
    for (int k = 0; k < m->nv; ++k) EXPECT_EQ(x->qvel[k], d->qvel[k]) << which << " qvel " << k;
  }
}

INSTANTIATE_TEST_SUITE_P(Integrations, PreparedStep,
                         ::testing::Values(PrepareCase{"the velocity form (I.2)", "implicit"},
                                           PrepareCase{"backward Euler (I.1), whose motors move at advance",
                                                       "backward_euler"}),
                         [](const ::testing::TestParamInfo<PrepareCase>& info) {
                           return std::string(info.param.integration);
                         });

// The plant's lookup-free access (for the per-step path) finds the integrator the lookup by name
// finds, and none under explicit integration.
TEST(PreparedStepOwner, ThePlantFindsTheIntegratorTheLookupByNameFinds) {
  for (const char* integration : {"implicit", "explicit"}) {
    ModelPtr model = HandWith(integration);
    const mjModel* m = model.get();
    DataPtr d = MakeData(m);
    const Plant plant(m);
    EXPECT_EQ(plant.implicit_integrator(d.get()), FindImplicitIntegrator(m, d.get())) << integration;
    EXPECT_EQ(plant.implicit_integrator(d.get()) == nullptr, std::string(integration) == "explicit") << integration;
  }
}

// A subset of the plant (a hand's, Plant::Subset) views the contacts and tendons it was given, in
// that order, and still finds the model's integrator: the first contact and the last instance,
// which own the model-wide services, may be outside it.
TEST(PreparedStepOwner, APlantSubsetViewsItsOwnElementsAndFindsTheModelsIntegrator) {
  ModelPtr model = HandWith("implicit");
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  const Plant plant(m);
  ASSERT_GE(plant.num_contacts(), 3);
  ASSERT_GE(plant.num_tendons(), 2);
  const Plant subset = plant.Subset({2, 1}, {1});
  ASSERT_EQ(subset.num_contacts(), 2);
  ASSERT_EQ(subset.num_tendons(), 1);
  EXPECT_EQ(subset.contact_instance(0), plant.contact_instance(2));
  EXPECT_EQ(subset.contact_instance(1), plant.contact_instance(1));
  EXPECT_EQ(subset.tendon_instance(0), plant.tendon_instance(1));
  EXPECT_EQ(subset.contact(d.get(), 0).name(), plant.contact(d.get(), 2).name());
  EXPECT_EQ(subset.ContactIndex(plant.contact(d.get(), 1).name()), 1);
  EXPECT_EQ(subset.ContactIndex(plant.contact(d.get(), 0).name()), -1);
  ASSERT_NE(plant.implicit_integrator(d.get()), nullptr);
  EXPECT_EQ(subset.implicit_integrator(d.get()), plant.implicit_integrator(d.get()));
  EXPECT_EQ(plant.Subset({}, {}).implicit_integrator(d.get()), plant.implicit_integrator(d.get()));
  EXPECT_THROW(plant.Subset({plant.num_contacts()}, {}), std::out_of_range);
}

TEST(PreparedStepWithoutASystem, ExplicitIntegrationAndRK4LeaveNothingToPrepare) {
  for (const char* integration : {"explicit", "implicit"}) {
    ModelPtr model = HandWith(integration);
    mjModel* m = model.get();
    const bool rk4 = std::string(integration) == "implicit";
    if (rk4) m->opt.integrator = mjINT_RK4;
    DataPtr d = MakeData(m), reference = MakeData(m);
    const ImplicitIntegrator* integrator = FindImplicitIntegrator(m, static_cast<const mjData*>(d.get()));
    EXPECT_EQ(integrator == nullptr, !rk4) << integration;
    for (int i = 0; i < 5; ++i) {
      mj_step1(m, d.get());
      if (integrator) {
        EXPECT_FALSE(integrator->pending()) << "RK4 latches nothing";
      }
      PrepareImplicitStep(m, d.get());
      mj_step2(m, d.get());
      mj_step1(m, reference.get());
      mj_step2(m, reference.get());
    }
    for (int k = 0; k < m->nv; ++k) EXPECT_EQ(d->qvel[k], reference->qvel[k]) << integration << " qvel " << k;
  }
}

}  // namespace
}  // namespace biomorph
