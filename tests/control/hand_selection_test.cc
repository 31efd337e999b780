// Which bodies, dofs, contacts and tendons are the hand holding an object (SelectHand), and the
// controller on a model holding more than its hand: its capture and its mass product on the
// hand's trees alone, its commands those of the hand alone.
#include "controller/mujoco/hand_selection.h"

#include <unistd.h>

#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "controller/mujoco/control_inputs.h"
#include "controller/mujoco/controller_settings.h"
#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/config.h"
#include "plugin/mujoco/model_loader.h"
#include "tests/control/hand_scenario.h"

namespace biomorph {
namespace {

// Two balls of 2 cm, "ball" on the floor and "other" either on the floor beside it or on top of
// it, each contact a biomorph rolling contact; with `tendon`, a biomorph tendon "link" from a site
// on one ball to a site on the other.
std::string TwoBalls(bool other_on_floor, bool tendon = false) {
  const std::string contact =
      "<config key='stiffness' value='1e4,0.1'/><config key='damping' value='2,2e-4'/></instance>";
  return std::string("<mujoco><option timestep='1e-4'/><worldbody><geom name='floor' type='plane' size='1 1 0.01'/>"
                     "<body name='ball' pos='0 0 0.02'><freejoint/><geom name='ball' size='0.02' mass='0.03'/>"
                     "<site name='ball_site' pos='0 0 0.02'/></body><body name='other' pos='") +
         (other_on_floor ? "0.1 0 0.02" : "0 0 0.06") +
         "'><freejoint/><geom name='other' size='0.02' mass='0.03'/><site name='other_site' pos='0 0 0.02'/>"
         "</body></worldbody>"
         "<contact><exclude body1='world' body2='ball'/><exclude body1='world' body2='other'/>"
         "<exclude body1='ball' body2='other'/></contact>" +
         (tendon ? "<tendon><spatial name='link'><site site='ball_site'/><site site='other_site'/></spatial></tendon>"
                 : "") +
         "<extension><plugin plugin='biomorph.contact'>"
         "<instance name='ball_floor'><config key='geom1' value='floor'/><config key='geom2' value='ball'/>" +
         contact + "<instance name='other_contact'><config key='geom1' value='" +
         (other_on_floor ? "floor" : "ball") + "'/><config key='geom2' value='other'/>" + contact + "</plugin>" +
         (tendon ? "<plugin plugin='biomorph.tendon'><instance name='link'><config key='stiffness' value='100'/>"
                   "</instance></plugin>"
                 : "") +
         "</extension></mujoco>";
}

// `text` as a file in the test's temporary folder, named for this process (ctest runs each case
// in a process of its own, two at once).
std::string WriteTemp(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

std::vector<int> Range(int begin, int end) {
  std::vector<int> out;
  for (int k = begin; k < end; ++k) out.push_back(k);
  return out;
}

struct SelectionCase {
  const char* sentence;
  bool other_on_floor;
  const char* object;
  std::vector<std::string> contacts;  // the hand's, by name
  std::vector<int> dofs;
  const char* left_out;
};

void PrintTo(const SelectionCase& c, std::ostream* os) { *os << c.sentence; }

class TwoBallSelection : public ::testing::TestWithParam<SelectionCase> {};

// The floor, a static body, joins nothing: a ball on the floor beside the object is another
// hand's, one on top of it is the hand's own.
TEST_P(TwoBallSelection, TakesTheBodiesContactsJoinToTheObject) {
  const SelectionCase& c = GetParam();
  const std::string path = WriteTemp("two_balls.xml", TwoBalls(c.other_on_floor));
  RemoveOnExit remove{path};
  ModelPtr model = LoadModel(path);
  DataPtr data = MakeData(model.get());
  const Plant plant(model.get());
  const HandSelection hand =
      SelectHand(model.get(), data.get(), plant, mj_name2id(model.get(), mjOBJ_BODY, c.object), path);
  std::vector<std::string> names;
  for (const int k : hand.contacts) names.push_back(plant.contact(data.get(), k).name());
  EXPECT_EQ(names, c.contacts);
  EXPECT_EQ(hand.dofs, c.dofs);
  EXPECT_TRUE(hand.tendons.empty());
  EXPECT_EQ(hand.left_out, c.left_out);
}

const SelectionCase kSelectionCases[] = {
    {"ABallBesideTheObjectOnTheFloorIsLeftOut", true, "ball", {"ball_floor"}, Range(0, 6), "body \"other\" is"},
    {"ABallOnTopOfTheObjectIsPartOfTheHand", false, "ball", {"ball_floor", "other_contact"}, Range(0, 12), ""},
    {"TheOtherBallOnTheFloorHoldsOnlyItself", true, "other", {"other_contact"}, Range(6, 12), "body \"ball\" is"},
};

INSTANTIATE_TEST_SUITE_P(Models, TwoBallSelection, ::testing::ValuesIn(kSelectionCases),
                         [](const auto& info) { return std::string(info.param.sentence); });

TEST(HandSelection, TheDefaultHandIsTheWholeModel) {
  ModelPtr model = LoadModel(HandModelPath());
  const mjModel* m = model.get();
  DataPtr data = MakeData(m);
  const Plant plant(m);
  const HandSelection hand = SelectHand(m, data.get(), plant, mj_name2id(m, mjOBJ_BODY, "object"), HandModelPath());
  EXPECT_EQ(hand.contacts, Range(0, plant.num_contacts()));
  EXPECT_EQ(hand.tendons, Range(0, plant.num_tendons()));
  EXPECT_EQ(hand.dofs, Range(0, m->nv));
  EXPECT_EQ(hand.left_out, "");
}

TEST(HandSelection, ATendonFromTheHandToABodyOutsideItIsAnError) {
  const std::string path = WriteTemp("two_balls_tendon.xml", TwoBalls(/*other_on_floor=*/true, /*tendon=*/true));
  RemoveOnExit remove{path};
  ModelPtr model = LoadModel(path);
  DataPtr data = MakeData(model.get());
  try {
    SelectHand(model.get(), data.get(), Plant(model.get()), mj_name2id(model.get(), mjOBJ_BODY, "ball"), path);
    ADD_FAILURE() << "accepted a tendon between two hands";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": biomorph.tendon \"link\": tendon: \"link\" spans the hand holding "
                                                "\"ball\" and body \"other\", which no chain of biomorph contacts "
                                                "joins to that object"),
              std::string::npos)
        << e.what();
  }
}

// The default hand with a loose ball beside it (its dofs after the hand's), written next to the
// default hand; removed by the caller's RemoveOnExit.
std::string HandWithLooseBall() {
  return EditedHandModel("loose_ball", [](std::string text) {
    return ReplaceAll(text, "</worldbody>",
                      "<body name='loose' pos='0.3 0.3 0.05'><freejoint/><geom size='0.02' mass='0.03'/></body>"
                      "</worldbody>");
  });
}

// The hand's rows of M q'' by the update's own product: bitwise MuJoCo's mj_mulM on them, and no
// other entry written.
TEST(HandSelection, TheHandsRowsOfTheMassProductAreMuJoCosBitwise) {
  const std::string path = HandWithLooseBall();
  RemoveOnExit remove{path};
  HandAtStart hand(path);
  const mjModel* m = hand.m;
  const std::vector<int>& rows = hand.controller.update().columns();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  std::vector<mjtNum> vec(m->nv), expected(m->nv), res(m->nv, 7.0);
  for (mjtNum& x : vec) x = uniform(rng);
  mj_mulM(m, hand.d, expected.data(), vec.data());
  internal::MultiplyMassRows(m, hand.d->M, rows, vec.data(), res.data());
  ASSERT_EQ(static_cast<int>(rows.size()), m->nv - 6);
  for (int i = 0; i < m->nv; ++i) {
    if (i < m->nv - 6) {
      EXPECT_EQ(res[i], expected[i]) << "row " << i;
    } else {
      EXPECT_EQ(res[i], 7.0) << "the ball's row " << i << " was written";
    }
  }
}

// A capture copies the hand's trees' arrays bitwise and leaves the ball's and the static bodies'
// entries zero.
TEST(HandSelection, ACaptureCopiesTheHandsTreesAlone) {
  const std::string path = HandWithLooseBall();
  RemoveOnExit remove{path};
  HandAtStart hand(path);
  const mjModel* m = hand.m;
  mjData* d = hand.d;
  for (int i = 0; i < 20; ++i) mj_step(m, d);  // the ball falls
  mj_forward(m, d);
  const ControlUpdate& u = hand.controller.update();
  ControlInputs in;
  in.Resize(m, u.plant(), u.columns());
  in.Capture(m, d, u.plant());
  const int ball = mj_name2id(m, mjOBJ_BODY, "loose"), ball_dof = m->body_dofadr[ball];
  ASSERT_EQ(ball, m->nbody - 1);
  ASSERT_NE(d->cvel[6 * ball + 5], 0.0) << "the ball moves";
  int static_bodies = 0;
  for (int b = 0; b < m->nbody; ++b) {
    const bool hand_body = b != ball && m->body_treeid[b] >= 0;  // the world and the palm are static
    static_bodies += m->body_treeid[b] < 0;
    for (int k = 0; k < 6; ++k) EXPECT_EQ(in.cvel(6 * b + k), hand_body ? d->cvel[6 * b + k] : 0.0) << b;
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(in.subtree_com(3 * b + k), hand_body ? d->subtree_com[3 * b + k] : 0.0) << b;
    }
  }
  EXPECT_GE(static_bodies, 2);
  for (int i = 0; i < m->nv; ++i) {
    const bool hand_dof = i < ball_dof;
    EXPECT_EQ(in.qvel(i), hand_dof ? d->qvel[i] : 0.0) << i;
    EXPECT_EQ(in.bias(i), hand_dof ? d->qfrc_bias[i] : 0.0) << i;
    for (int k = 0; k < 6; ++k) {
      EXPECT_EQ(in.cdof(6 * i + k), hand_dof ? d->cdof[6 * i + k] : 0.0) << i;
      EXPECT_EQ(in.cdof_dot(6 * i + k), hand_dof ? d->cdof_dot[6 * i + k] : 0.0) << i;
    }
  }
  const int ball_M = m->M_rowadr[ball_dof];
  for (int k = 0; k < m->nC; ++k) EXPECT_EQ(in.M(k), k < ball_M ? d->M[k] : 0.0) << k;
}

// The default hand with a loose ball far from it: the controller's hand is the same bodies, and
// its commands are the same numbers, the ball's dofs standing outside its columns.
TEST(HandSelection, ALooseBallBesideTheHandLeavesTheCommandsUnchanged) {
  const std::string path = HandWithLooseBall();
  RemoveOnExit remove{path};
  HandAtStart with_ball(path), hand(HandModelPath());
  ASSERT_EQ(with_ball.m->nv, hand.m->nv + 6);
  const ControlUpdate& u = with_ball.controller.update();
  EXPECT_EQ(u.columns(), Range(0, hand.m->nv));
  EXPECT_EQ(u.bodies_left_out(), "body \"loose\" is");
  EXPECT_EQ(u.plant().num_contacts(), hand.controller.plant().num_contacts());
  EXPECT_EQ(u.plant().num_tendons(), hand.controller.plant().num_tendons());
  // A closed loop of 0.1 s on each: the hand's state and the commands stay the same numbers.
  for (int step = 0; step < 50; ++step) {
    ASSERT_TRUE(with_ball.controller.Step(with_ball.m, with_ball.d));
    ASSERT_TRUE(hand.controller.Step(hand.m, hand.d));
  }
  ASSERT_GT(hand.controller.report().updates, 10);
  EXPECT_EQ(with_ball.controller.report().updates, hand.controller.report().updates);
  for (int i = 0; i < hand.m->nq; ++i) EXPECT_NEAR(with_ball.d->qpos[i], hand.d->qpos[i], 1e-12) << "qpos " << i;
  for (int a = 0; a < hand.m->nu; ++a) EXPECT_NEAR(with_ball.d->ctrl[a], hand.d->ctrl[a], 1e-12) << "ctrl " << a;
  EXPECT_NEAR(with_ball.controller.report().commanded_margin, hand.controller.report().commanded_margin, 1e-9);
  // The ball fell on: the controller did not hold it.
  EXPECT_LT(with_ball.d->qpos[hand.m->nq + 2], 0.05);
}

// An object that no biomorph contact touches has no hand: the controller refuses it by name.
TEST(HandSelection, AnObjectNoContactHoldsIsAnError) {
  const std::string path = HandWithLooseBall();
  RemoveOnExit remove{path};
  ModelPtr model = LoadModel(path);
  ControllerSettings settings = ReadControllerSettings(model.get(), path);
  settings.object = "loose";
  const std::string message = ControllerRefusal(model.get(), settings, path);
  EXPECT_NE(message.find(path + ": biomorph:controller: object: \"loose\" is held by no biomorph contact"),
            std::string::npos)
      << message;
}

// StepHands with the hand's one controller takes HandController::Step's numbers; a diverged step
// marks every controller given, and later steps leave the data alone until each is reset.
TEST(StepHands, WithOneControllerIsItsStepAndADivergenceStopsEveryController) {
  const std::string path = HandWithLooseBall();
  RemoveOnExit remove{path};
  HandAtStart stepped(path), by_hands(path);
  for (int step = 0; step < 40; ++step) {
    ASSERT_TRUE(stepped.controller.Step(stepped.m, stepped.d));
    ASSERT_TRUE(StepHands(by_hands.m, by_hands.d, {&by_hands.controller}));
  }
  for (int i = 0; i < stepped.m->nq; ++i) EXPECT_EQ(by_hands.d->qpos[i], stepped.d->qpos[i]) << "qpos " << i;
  for (int a = 0; a < stepped.m->nu; ++a) EXPECT_EQ(by_hands.d->ctrl[a], stepped.d->ctrl[a]) << "ctrl " << a;

  // A second controller of the same hand on the same data stands for another hand's.
  HandController other(by_hands.m, ReadControllerSettings(by_hands.m, path), path);
  by_hands.d->qvel[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(StepHands(by_hands.m, by_hands.d, {&by_hands.controller, &other}));
  EXPECT_TRUE(by_hands.controller.diverged());
  EXPECT_TRUE(other.diverged());
  const double time = by_hands.d->time;
  EXPECT_FALSE(StepHands(by_hands.m, by_hands.d, {&other}));
  EXPECT_EQ(by_hands.d->time, time) << "a diverged controller's step leaves the data alone";
  by_hands.controller.Reset(by_hands.d);
  other.Reset(by_hands.d);
  EXPECT_TRUE(StepHands(by_hands.m, by_hands.d, {&by_hands.controller, &other}));
}

}  // namespace
}  // namespace biomorph
