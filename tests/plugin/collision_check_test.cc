// MujocoCollision (collision_check.h) says whether MuJoCo collides a geom pair; here it is compared
// with what MuJoCo's own mj_collision produces for pairs placed in overlap: a table of the rules
// (contype/conaffinity, same body, weld, parent filter, <exclude>, explicit <pair>, dof-less
// bodies), then random piles of overlapping geoms with random bits.
#include <algorithm>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "plugin/mujoco/collision_check.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

// The geom pairs MuJoCo's collision detection made contacts for at d's pose.
std::set<std::pair<int, int>> MujocoContacts(const mjModel* m, mjData* d) {
  mj_fwdPosition(m, d);
  std::set<std::pair<int, int>> pairs;
  for (int i = 0; i < d->ncon; ++i) {
    const int a = d->contact[i].geom1, b = d->contact[i].geom2;
    pairs.emplace(std::min(a, b), std::max(a, b));
  }
  return pairs;
}

struct CollisionCase {
  const char* sentence;
  // MJCF: two overlapping spheres named "a" and "b" (radius 0.05, centres 0.05 apart) in whatever
  // bodies the case puts them.
  const char* xml;
  bool collides;  // what MuJoCo does (and MujocoCollision must say)
};

#define SPHERE(name, extra) "<geom name=\"" name "\" type=\"sphere\" size=\"0.05\" " extra "/>"

const CollisionCase kCases[] = {
    {"TwoFreeBodiesWithDefaultBits",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "") "</body>"
     "<body pos='0.05 0 1'><freejoint/>" SPHERE("b", "") "</body></worldbody>",
     true},
    {"ContypeAndConaffinityZeroOnOne",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "contype='0' conaffinity='0'") "</body>"
     "<body pos='0.05 0 1'><freejoint/>" SPHERE("b", "") "</body></worldbody>",
     false},
    {"ContypeOfOneMatchesConaffinityOfTheOther",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "contype='2' conaffinity='0'") "</body>"
     "<body pos='0.05 0 1'><freejoint/>" SPHERE("b", "contype='0' conaffinity='2'") "</body></worldbody>",
     true},
    {"MatchingContypesAloneDoNotCollide",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "contype='1' conaffinity='0'") "</body>"
     "<body pos='0.05 0 1'><freejoint/>" SPHERE("b", "contype='1' conaffinity='0'") "</body></worldbody>",
     false},
    {"DisjointBitsDoNotCollide",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "contype='1' conaffinity='1'") "</body>"
     "<body pos='0.05 0 1'><freejoint/>" SPHERE("b", "contype='2' conaffinity='2'") "</body></worldbody>",
     false},
    {"TwoGeomsOfOneBody",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "") SPHERE("b", "pos='0.05 0 0'") "</body></worldbody>",
     false},
    {"AChildWeldedToItsParent",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "") "<body pos='0.05 0 0'>" SPHERE("b", "")
     "</body></body></worldbody>",
     false},
    {"AHingedChildAndItsParentAreFilteredAsParent",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "")
     "<body pos='0.05 0 0'><joint type='hinge'/>" SPHERE("b", "") "</body></body></worldbody>",
     false},
    {"AHingedChildAndItsParentCollideWithFilterparentDisabled",
     "<option><flag filterparent='disable'/></option><worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "")
     "<body pos='0.05 0 0'><joint type='hinge'/>" SPHERE("b", "") "</body></body></worldbody>",
     true},
    {"AGrandchildAndItsGrandparentAreNotParentFiltered",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "")
     "<body pos='0.3 0 0'><joint type='hinge'/><geom type='capsule' size='0.01' fromto='0 0 0 0 0 0.1' contype='0' "
     "conaffinity='0'/><body pos='-0.25 0 0'><joint type='hinge'/>" SPHERE("b", "") "</body></body></body></worldbody>",
     true},
    {"AWorldGeomAndAHingedTopLevelBody",
     "<worldbody>" SPHERE("a", "pos='0 0 1'") "<body pos='0.05 0 1'><joint type='hinge'/>" SPHERE("b", "")
     "</body></worldbody>",
     true},
    {"AWorldGeomAndAStaticBody",
     "<worldbody>" SPHERE("a", "pos='0 0 1'") "<body pos='0.05 0 1'>" SPHERE("b", "") "</body></worldbody>",
     false},
    {"AWorldGeomAndAMocapBody",
     "<worldbody>" SPHERE("a", "pos='0 0 1'") "<body mocap='true' pos='0.05 0 1'>" SPHERE("b", "")
     "</body></worldbody>",
     false},
    {"AMocapBodyAndAFreeBody",
     "<worldbody><body mocap='true' pos='0 0 1'>" SPHERE("a", "") "</body>"
     "<body pos='0.05 0 1'><freejoint/>" SPHERE("b", "") "</body></worldbody>",
     true},
    {"ExcludedBodies",
     "<worldbody><body name='A' pos='0 0 1'><freejoint/>" SPHERE("a", "") "</body>"
     "<body name='B' pos='0.05 0 1'><freejoint/>" SPHERE("b", "") "</body></worldbody>"
     "<contact><exclude body1='A' body2='B'/></contact>",
     false},
    {"AnExcludeOfOtherBodiesChangesNothing",
     "<worldbody><body name='A' pos='0 0 1'><freejoint/>" SPHERE("a", "") "</body>"
     "<body name='B' pos='0.05 0 1'><freejoint/>" SPHERE("b", "") "</body>"
     "<body name='C' pos='3 0 1'><freejoint/>" SPHERE("c", "") "</body></worldbody>"
     "<contact><exclude body1='A' body2='C'/></contact>",
     true},
    {"AnExplicitPairOfNonCollidingGeoms",
     "<worldbody><body pos='0 0 1'><freejoint/>" SPHERE("a", "contype='0' conaffinity='0'") "</body>"
     "<body pos='0.05 0 1'><freejoint/>" SPHERE("b", "contype='0' conaffinity='0'") "</body></worldbody>"
     "<contact><pair geom1='a' geom2='b'/></contact>",
     true},
    {"AnExplicitPairOfExcludedBodies",
     "<worldbody><body name='A' pos='0 0 1'><freejoint/>" SPHERE("a", "contype='0' conaffinity='0'") "</body>"
     "<body name='B' pos='0.05 0 1'><freejoint/>" SPHERE("b", "contype='0' conaffinity='0'") "</body></worldbody>"
     "<contact><pair geom1='b' geom2='a'/><exclude body1='A' body2='B'/></contact>",
     true},
};

// How gtest names a case in its output (instead of its bytes).
void PrintTo(const CollisionCase& c, std::ostream* os) { *os << c.sentence; }

class MujocoCollisionTable : public ::testing::TestWithParam<CollisionCase> {};

TEST_P(MujocoCollisionTable, AgreesWithMuJoCosCollisionDetection) {
  const CollisionCase& c = GetParam();
  const std::string path = test::WriteModel(std::string("collision_") + c.sentence + ".xml",
                                            std::string("<mujoco>") + c.xml + "</mujoco>");
  ModelPtr model = LoadModel(path);
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  const int a = mj_name2id(m, mjOBJ_GEOM, "a"), b = mj_name2id(m, mjOBJ_GEOM, "b");
  ASSERT_GE(a, 0);
  ASSERT_GE(b, 0);
  ASSERT_LT(mj_geomDistance(m, d.get(), a, b, 1.0, nullptr), 0.0) << "the case must place a and b in overlap";
  const bool mujoco = MujocoContacts(m, d.get()).count({std::min(a, b), std::max(a, b)}) > 0;
  EXPECT_EQ(mujoco, c.collides) << "the table's statement about MuJoCo is wrong";
  const std::string reason = MujocoCollision(m, a, b);
  EXPECT_EQ(!reason.empty(), c.collides) << reason;
  EXPECT_EQ(MujocoCollision(m, b, a), reason) << "symmetric";
}

INSTANTIATE_TEST_SUITE_P(Rules, MujocoCollisionTable, ::testing::ValuesIn(kCases),
                         [](const ::testing::TestParamInfo<CollisionCase>& info) { return info.param.sentence; });

// A pile of overlapping geoms: world geoms, a chain of hinged bodies (parent filtering), a static
// child welded to its parent, a static top-level body, free bodies, random contype/conaffinity
// bits and a random exclude.
std::string PileXml(unsigned seed, bool filterparent) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> bits(0, 3);
  auto geom = [&](const std::string& name, const std::string& pos) {
    std::ostringstream g;
    g << "<geom name=\"" << name << "\" type=\"sphere\" size=\"0.05\" pos=\"" << pos << "\" contype=\"" << bits(rng)
      << "\" conaffinity=\"" << bits(rng) << "\"/>";
    return g.str();
  };
  std::ostringstream x;
  x << "<mujoco>";
  if (!filterparent) x << "<option><flag filterparent=\"disable\"/></option>";
  x << "<worldbody>" << geom("w1", "0 0 0.03") << geom("w2", "0.04 0 0.03");
  x << "<body name=\"a\" pos=\"0 0 0.05\"><joint type=\"hinge\" axis=\"0 1 0\"/>" << geom("a1", "0 0 0")
    << geom("a2", "0.03 0 0") << "<body name=\"b\" pos=\"0.03 0 0\"><joint type=\"hinge\" axis=\"0 1 0\"/>"
    << geom("b1", "0 0 0") << "<body name=\"welded\" pos=\"0.01 0 0\">" << geom("bw", "0 0 0") << "</body>"
    << "<body name=\"c\" pos=\"0.02 0 0\"><joint type=\"hinge\" axis=\"0 1 0\"/>" << geom("c1", "0 0 0")
    << "</body></body></body>";
  x << "<body name=\"static\" pos=\"0.02 0.02 0.05\">" << geom("s1", "0 0 0") << "</body>";
  for (int i = 0; i < 4; ++i) {
    x << "<body name=\"f" << i << "\" pos=\"" << 0.02 * i << " 0.03 0.06\"><freejoint/>"
      << geom("f" + std::to_string(i), "0 0 0") << "</body>";
  }
  const char* bodies[] = {"a", "b", "c", "f0", "f1", "f2", "f3"};
  std::uniform_int_distribution<int> pick(0, 6);
  const int e1 = pick(rng);
  int e2 = pick(rng);
  if (e2 == e1) e2 = (e1 + 1) % 7;
  x << "</worldbody><contact><exclude body1=\"" << bodies[e1] << "\" body2=\"" << bodies[e2]
    << "\"/></contact></mujoco>";
  return x.str();
}

TEST(MujocoCollisionPile, AgreesWithMuJoCoForEveryOverlappingPair) {
  int overlapping = 0, collided = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    for (bool filterparent : {true, false}) {
      ModelPtr model = LoadModel(test::WriteModel("pile.xml", PileXml(seed, filterparent)));
      const mjModel* m = model.get();
      DataPtr d = MakeData(m);
      const auto contacts = MujocoContacts(m, d.get());
      for (int g1 = 0; g1 < m->ngeom; ++g1) {
        for (int g2 = g1 + 1; g2 < m->ngeom; ++g2) {
          const bool predicted = !MujocoCollision(m, g1, g2).empty();
          const bool mujoco = contacts.count({g1, g2}) > 0;
          // A contact MuJoCo made is one MujocoCollision predicts; an overlapping pair it predicts
          // is one MuJoCo makes a contact for.
          if (mujoco) {
            EXPECT_TRUE(predicted) << "seed " << seed << " " << mj_id2name(m, mjOBJ_GEOM, g1) << "-"
                                   << mj_id2name(m, mjOBJ_GEOM, g2);
            ++collided;
          }
          if (mj_geomDistance(m, d.get(), g1, g2, 1.0, nullptr) < -1e-6) {
            ++overlapping;
            EXPECT_EQ(predicted, mujoco) << "seed " << seed << " filterparent " << filterparent << " "
                                         << mj_id2name(m, mjOBJ_GEOM, g1) << "-" << mj_id2name(m, mjOBJ_GEOM, g2);
          }
        }
      }
    }
  }
  EXPECT_GT(overlapping, 500);  // the piles do overlap
  EXPECT_GT(collided, 100);     // and MuJoCo does collide many of their pairs
}

// The scene of tests/plugin/models/filter_scene.xml: MuJoCo's contact between the box and the
// table is untouched by the plugin (the box falls and rests on it), the pair the plugin owns is
// excluded in the model, and the ball rests on the floor through the plugin.
TEST(MujocoCollisionScene, TheOwnedPairIsExcludedAndEveryOtherPairIsMuJoCos) {
  ModelPtr model = LoadModel(test::TestModelPath("filter_scene.xml"));
  const mjModel* m = model.get();
  DataPtr d = MakeData(m);
  const int floor = mj_name2id(m, mjOBJ_GEOM, "floor"), ball = mj_name2id(m, mjOBJ_GEOM, "ball");
  const int box = mj_name2id(m, mjOBJ_GEOM, "box"), table = mj_name2id(m, mjOBJ_GEOM, "table");
  EXPECT_EQ(MujocoCollision(m, floor, ball), "");
  EXPECT_NE(MujocoCollision(m, box, table), "");
  // Without its <exclude> and <extension> MuJoCo collides the ball and the floor.
  ModelPtr plain = test::LoadPlain(test::TestModelPath("filter_scene.xml"), true);
  DataPtr dp = MakeData(plain.get());
  EXPECT_TRUE(MujocoContacts(plain.get(), dp.get()).count({std::min(floor, ball), std::max(floor, ball)}));

  const Plant plant(m);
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
  mj_forward(m, d.get());
  EXPECT_NEAR(plant.contact(d.get(), 0).force()(2), 0.03 * 9.81, 0.03 * 9.81 * 0.01);
}

}  // namespace
}  // namespace biomorph
