// MuJoCo's own collision rows are off for owned pairs and untouched for everything else.
#include <algorithm>
#include <random>
#include <set>
#include <sstream>
#include <utility>

#include <gtest/gtest.h>

#include "plugin/mujoco/contact_filter.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::DataPtr;
using test::MakeData;

std::set<std::pair<int, int>> ContactPairs(const mjModel* m, mjData* d) {
  mj_forward(m, d);
  std::set<std::pair<int, int>> pairs;
  for (int i = 0; i < d->ncon; ++i) {
    const int a = d->contact[i].geom1, b = d->contact[i].geom2;
    pairs.emplace(std::min(a, b), std::max(a, b));
  }
  return pairs;
}

int DefaultOnly(const mjModel* m, mjData*, int g1, int g2) { return DefaultContactFilter(m, g1, g2); }

// A pile of overlapping geoms: world geoms, a chain of hinged bodies (parent filtering), a
// static child body welded to the world, free bodies, random contype/conaffinity bits.
std::string PileXml(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> bits(0, 3);
  auto geom = [&](const std::string& name, const std::string& pos) {
    std::ostringstream g;
    g << "<geom name=\"" << name << "\" type=\"sphere\" size=\"0.05\" pos=\"" << pos
      << "\" contype=\"" << bits(rng) << "\" conaffinity=\"" << bits(rng) << "\"/>";
    return g.str();
  };
  std::ostringstream x;
  x << "<mujoco><worldbody>" << "<geom name=\"floor\" type=\"plane\" size=\"1 1 0.1\"/>"
    << geom("w1", "0 0 0.03") << geom("w2", "0.04 0 0.03");
  x << "<body name=\"a\" pos=\"0 0 0.05\"><joint type=\"hinge\" axis=\"0 1 0\"/>"
    << geom("a1", "0 0 0") << geom("a2", "0.03 0 0")
    << "<body name=\"b\" pos=\"0.03 0 0\"><joint type=\"hinge\" axis=\"0 1 0\"/>"
    << geom("b1", "0 0 0")
    << "<body name=\"welded\" pos=\"0.01 0 0\">" << geom("bw", "0 0 0") << "</body>"
    << "<body name=\"c\" pos=\"0.02 0 0\"><joint type=\"hinge\" axis=\"0 1 0\"/>"
    << geom("c1", "0 0 0") << "</body></body></body>";
  x << "<body name=\"static\" pos=\"0.02 0.02 0.05\">" << geom("s1", "0 0 0") << "</body>";
  for (int i = 0; i < 4; ++i) {
    x << "<body pos=\"" << 0.02 * i << " 0.03 0.06\"><freejoint/>"
      << geom("f" + std::to_string(i), "0 0 0") << "</body>";
  }
  x << "</worldbody></mujoco>";
  return x.str();
}

TEST(ContactFilter, ReproducesMuJoCosBuiltInFilter) {
  mjfConFilt saved = mjcb_contactfilter;
  int compared = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    const std::string path = test::WriteModel("pile.xml", PileXml(seed));
    test::PlainModelPtr model = test::LoadPlain(path);
    ASSERT_NE(model, nullptr);
    DataPtr d = MakeData(model.get());
    for (int parent_filter = 0; parent_filter < 2; ++parent_filter) {
      if (parent_filter) {
        model->opt.disableflags &= ~mjDSBL_FILTERPARENT;
      } else {
        model->opt.disableflags |= mjDSBL_FILTERPARENT;
      }
      mjcb_contactfilter = nullptr;  // MuJoCo's built-in test
      const auto builtin = ContactPairs(model.get(), d.get());
      mjcb_contactfilter = &DefaultOnly;  // the reproduction, installed as a callback
      const auto reproduced = ContactPairs(model.get(), d.get());
      EXPECT_EQ(builtin, reproduced) << "seed " << seed << " parent filter " << parent_filter;
      compared += static_cast<int>(builtin.size());
    }
  }
  mjcb_contactfilter = saved;
  EXPECT_GT(compared, 100);  // the scenes do produce contacts
}

TEST(ContactFilter, OwnedPairsOffEverythingElseUntouched) {
  const std::string path = std::string(BIOMORPH_PLUGIN_TEST_MODEL_DIR) + "/filter_scene.xml";
  ModelPtr model = LoadModel(path);
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  const int floor = mj_name2id(m, mjOBJ_GEOM, "floor"), ball = mj_name2id(m, mjOBJ_GEOM, "ball");
  const int box = mj_name2id(m, mjOBJ_GEOM, "box"), table = mj_name2id(m, mjOBJ_GEOM, "table");
  const std::pair<int, int> owned(std::min(floor, ball), std::max(floor, ball));

  // Reference: MuJoCo alone (its own filter) on the same state.
  mjfConFilt plugin_filter = mjcb_contactfilter;
  mjcb_contactfilter = nullptr;
  auto reference = ContactPairs(m, d.get());
  mjcb_contactfilter = plugin_filter;
  const auto with_plugin = ContactPairs(m, d.get());
  EXPECT_TRUE(reference.count(owned));  // MuJoCo would collide ball and floor ...
  EXPECT_FALSE(with_plugin.count(owned));  // ... the plugin owns that pair
  reference.erase(owned);
  EXPECT_EQ(reference, with_plugin);

  // The box falls onto the table and stays on it through MuJoCo's contact.
  const int box_body = m->geom_bodyid[box];
  bool met_table = false;
  for (int i = 0; i < 5000; ++i) {  // 0.5 s
    mj_step(m, d.get());
    for (int c = 0; c < d->ncon; ++c) {
      const int a = d->contact[c].geom1, b = d->contact[c].geom2;
      EXPECT_FALSE((a == floor && b == ball) || (a == ball && b == floor));
      if ((a == box && b == table) || (a == table && b == box)) met_table = true;
    }
  }
  EXPECT_TRUE(met_table);
  const double table_top = 0.1, half = 0.02;
  EXPECT_NEAR(d->xpos[3 * box_body + 2], table_top + half, 2e-3);
  EXPECT_LT(std::abs(d->qvel[m->jnt_dofadr[m->body_jntadr[box_body]] + 2]), 1e-2);
  // The ball still rests on the floor through the plugin.
  const PluginInstance& p = *FindInstance(m);
  EXPECT_NEAR(GetContact(p, d.get(), 0).force()(2), 0.03 * 9.81, 0.03 * 9.81 * 0.01);
}

}  // namespace
}  // namespace biomorph
