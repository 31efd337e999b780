// No heap allocation after Attach: this executable replaces the global operator new to count
// calls, then steps attached models (passive callback, contact filter, queries).
#include <atomic>
#include <cstdlib>
#include <fstream>
#include <new>
#include <sstream>

#include <gtest/gtest.h>

#include "tests/plugin/plugin_test_util.h"

namespace {
std::atomic<long> g_news{0};
}  // namespace

void* operator new(std::size_t size) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  g_news.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace biomorph {
namespace {

using test::DataPtr;
using test::MakeData;

long CountNewsWhileStepping(const std::string& path, int integrator, double toss = 0.0) {
  ModelPtr model = LoadModel(path);
  mjModel* m = model.get();
  m->opt.integrator = integrator;
  const PluginInstance& p = *FindInstance(m);
  DataPtr d = MakeData(m);
  mj_step(m, d.get());  // first step initialises the state
  d->qvel[m->nv - 4] += toss;  // a free body's z velocity: separate a unilateral contact
  const long before = g_news.load();
  double sink = 0.0;
  for (int i = 0; i < 500; ++i) {
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 1e-3 * std::sin(1e-2 * i + a);
    mj_step(m, d.get());
    for (size_t k = 0; k < p.contacts.size(); ++k) {
      sink += GetContact(p, d.get(), static_cast<int>(k)).force()(2);
    }
    for (size_t j = 0; j < p.tendons.size(); ++j) {
      sink += GetTendon(p, d.get(), static_cast<int>(j)).tension();
    }
    sink += PotentialEnergy(p, d.get());
  }
  const long news = g_news.load() - before;
  EXPECT_TRUE(std::isfinite(sink));
  return news;
}

TEST(PluginAllocation, NoOperatorNewWhileStepping) {
  std::vector<std::string> models = {test::ModelPath("rolling_hinge.xml"),
                                     test::ModelPath("saddle_joint.xml"),
                                     test::ModelPath("sphere_plane.xml")};
  if (std::ifstream(test::ModelPath("hand3.xml")).good()) {
    models.push_back(test::ModelPath("hand3.xml"));
  }
  for (const std::string& path : models) {
    for (int integrator : {mjINT_EULER, mjINT_RK4}) {
      EXPECT_EQ(CountNewsWhileStepping(path, integrator), 0) << path << " integrator " << integrator;
    }
  }
}

TEST(PluginAllocation, NoOperatorNewWhileAUnilateralContactIsOpen) {
  // The ball is tossed: while in the air its anchors are re-seated by the contact search.
  std::ifstream in(std::string(BIOMORPH_PLUGIN_TEST_MODEL_DIR) + "/bouncing_ball.xml");
  std::stringstream xml;
  xml << in.rdbuf();
  const std::string path = test::WriteModel(
      "bouncing_ball_alloc.xml", test::Substitute(xml.str(), "@SLIP@", "slip=true friction=0.3"));
  EXPECT_EQ(CountNewsWhileStepping(path, mjINT_EULER, 0.3), 0);
}

TEST(PluginAllocation, NoOperatorNewWithPassiveRolling) {
  // The saddle pressed by its tendons: the energy projection of the rolling advance runs.
  int edited = 0;
  const std::string path =
      test::WithKeyOnEveryContact("saddle_joint.xml", "passive_rolling=true", "saddle_passive_alloc.xml", &edited);
  ASSERT_GT(edited, 0);
  EXPECT_EQ(CountNewsWhileStepping(path, mjINT_EULER), 0);
}

TEST(PluginAllocation, CounterSeesAllocations) {  // the replaced operator new is in effect
  const long before = g_news.load();
  std::vector<int>* v = new std::vector<int>(100);
  delete v;
  EXPECT_GE(g_news.load() - before, 2);
}

}  // namespace
}  // namespace biomorph
