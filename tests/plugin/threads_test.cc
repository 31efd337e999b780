// Nothing in the plugins is global: several mjData of one model stepped in parallel threads give
// bitwise the results of stepping them one at a time, and several models live in one process at
// once, interleaved or in parallel, each with its own instances.
#include <cmath>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::ModelPath;
using test::SameBits;

// What a run ends with: the state and the last passive forces, and the plant's outputs.
struct Final {
  std::vector<mjtNum> qpos, qvel, plugin_state, qfrc_passive;
  std::vector<double> forces;
};

// Runs `steps` steps of a fresh mjData of m, driven by variant `k` (its own motor pattern and kick),
// making the mjData in the calling thread.
Final Simulate(const mjModel* m, int k, int steps) {
  DataPtr d = MakeData(m);
  const Plant plant(m);
  d->qvel[m->nv - 1] += 0.5 * k;  // the last free body spins differently in every run
  double energy = 0.0;
  for (int i = 0; i < steps; ++i) {
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 1e-3 * std::sin(3.0 * d->time + a + k);
    mj_step(m, d.get());
    energy += plant.PotentialEnergy(d.get());
  }
  Final f;
  f.qpos.assign(d->qpos, d->qpos + m->nq);
  f.qvel.assign(d->qvel, d->qvel + m->nv);
  f.plugin_state.assign(d->plugin_state, d->plugin_state + m->npluginstate);
  f.qfrc_passive.assign(d->qfrc_passive, d->qfrc_passive + m->nv);
  for (int c = 0; c < plant.num_contacts(); ++c) {
    for (int i = 0; i < 6; ++i) f.forces.push_back(plant.contact(d.get(), c).force()(i));
  }
  f.forces.push_back(energy);
  return f;
}

::testing::AssertionResult Same(const Final& a, const Final& b) {
  auto same = [](const std::vector<double>& x, const std::vector<double>& y) {
    return x.size() == y.size() && SameBits(x.data(), y.data(), static_cast<int>(x.size()));
  };
  if (!same(a.qpos, b.qpos)) return ::testing::AssertionFailure() << "qpos differs";
  if (!same(a.qvel, b.qvel)) return ::testing::AssertionFailure() << "qvel differs";
  if (!same(a.plugin_state, b.plugin_state)) return ::testing::AssertionFailure() << "plugin_state differs";
  if (!same(a.qfrc_passive, b.qfrc_passive)) return ::testing::AssertionFailure() << "qfrc_passive differs";
  if (!same(a.forces, b.forces)) return ::testing::AssertionFailure() << "the outputs differ";
  return ::testing::AssertionSuccess();
}

TEST(PluginThreads, SeveralMjDataOfOneModelInParallelThreadsGiveTheResultsOfOneAtATime) {
  ModelPtr model = LoadModel(ModelPath("hand3.xml"));
  const mjModel* m = model.get();
  const int runs = 4, steps = 1000;
  std::vector<Final> sequential, parallel(runs);
  for (int k = 0; k < runs; ++k) sequential.push_back(Simulate(m, k, steps));
  std::vector<std::thread> threads;
  for (int k = 0; k < runs; ++k) threads.emplace_back([&, k] { parallel[k] = Simulate(m, k, steps); });
  for (std::thread& t : threads) t.join();
  for (int k = 0; k < runs; ++k) EXPECT_TRUE(Same(sequential[k], parallel[k])) << "run " << k;
  // The runs themselves differ (each mjData has its own state).
  EXPECT_FALSE(Same(sequential[0], sequential[1]));
}

TEST(PluginThreads, SeveralModelsInOneProcessInterleavedOrInParallel) {
  ModelPtr sphere = LoadModel(ModelPath("sphere_plane.xml"));
  ModelPtr hinge = LoadModel(ModelPath("rolling_hinge.xml"));
  ModelPtr saddle = LoadModel(ModelPath("saddle_joint.xml"));
  EXPECT_EQ(Plant(sphere.get()).contact_instance(0), 0);
  EXPECT_EQ(Plant(sphere.get()).num_tendons(), 0);
  EXPECT_EQ(Plant(hinge.get()).num_tendons(), 2);
  EXPECT_EQ(Plant(saddle.get()).num_tendons(), 4);
  const mjModel* models[] = {sphere.get(), hinge.get(), saddle.get()};
  const int steps = 1000;

  // One at a time.
  std::vector<Final> alone;
  for (const mjModel* m : models) alone.push_back(Simulate(m, 1, steps));

  // Interleaved step by step in one thread.
  std::vector<DataPtr> data;
  for (const mjModel* m : models) {
    data.push_back(MakeData(m));
    data.back()->qvel[m->nv - 1] += 0.5;
  }
  std::vector<double> energy(3, 0.0);
  for (int i = 0; i < steps; ++i) {
    for (int k = 0; k < 3; ++k) {
      const mjModel* m = models[k];
      mjData* d = data[k].get();
      for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 1e-3 * std::sin(3.0 * d->time + a + 1);
      mj_step(m, d);
      energy[k] += Plant(m).PotentialEnergy(d);
    }
  }
  for (int k = 0; k < 3; ++k) {
    const mjModel* m = models[k];
    EXPECT_TRUE(SameBits(data[k]->qpos, alone[k].qpos.data(), m->nq)) << mj_id2name(m, mjOBJ_PLUGIN, 0);
    EXPECT_TRUE(SameBits(data[k]->plugin_state, alone[k].plugin_state.data(), m->npluginstate));
    EXPECT_EQ(energy[k], alone[k].forces.back());
  }

  // In parallel, one thread per model.
  std::vector<Final> parallel(3);
  std::vector<std::thread> threads;
  for (int k = 0; k < 3; ++k) threads.emplace_back([&, k] { parallel[k] = Simulate(models[k], 1, steps); });
  for (std::thread& t : threads) t.join();
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(Same(alone[k], parallel[k])) << k;
}

}  // namespace
}  // namespace biomorph
