// The biomorph:controller element: defaults, every key read, and errors naming file, element,
// field and value. Also the HandController's structural checks (object body, square hand Jacobian).
#include "controller/mujoco/controller_settings.h"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "controller/mujoco/hand_controller.h"
#include "plugin/mujoco/model_loader.h"
#include "tests/control/hand_scenario.h"

namespace biomorph {
namespace {

// A model with only a custom text element (no plugin configuration needed to read settings).
// A model from MJCF text (nullptr, with the error in the test's output, if it does not load).
mjModel* LoadString(const std::string& name, const std::string& xml) {
  mjVFS vfs;
  mj_defaultVFS(&vfs);
  mj_addBufferVFS(&vfs, name.c_str(), xml.data(), static_cast<int>(xml.size()));
  char error[1000] = "";
  mjModel* m = mj_loadXML(name.c_str(), &vfs, error, sizeof(error));
  mj_deleteVFS(&vfs);
  EXPECT_NE(m, nullptr) << error;
  return m;
}

// A free ball, a timestep and one custom text element `name` with `data`.
std::string BallModel(const std::string& data, const std::string& timestep = "0.0005",
                      const std::string& name = "biomorph:controller") {
  return "<mujoco><option timestep='" + timestep +
         "'/><worldbody><body name='ball'><freejoint/><geom size='0.01'/></body></worldbody><custom><text name='" +
         name + "' data='" + data + "'/></custom></mujoco>";
}

struct TextModel {
  mjModel* m = nullptr;
  explicit TextModel(const std::string& data) : m(LoadString("settings.xml", BallModel(data))) {}
  ~TextModel() { mj_deleteModel(m); }
};

std::string ErrorOf(const std::string& data) {
  TextModel model(data);
  EXPECT_NE(model.m, nullptr);
  try {
    ReadControllerSettings(model.m, "x.xml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(ControllerSettings, ReadsEveryKey) {
  TextModel model(
      "object=ball rate=500 kp=100 kv=20 start=0.2 duration=1.5 translation=0,0,0.01 axis=1,0,0 angle_deg=90 "
      "kappa=0.2 beta=0.01 internal=zero warm_start=false warm_start_order=1 basis=banded delay=period worker=false");
  ASSERT_NE(model.m, nullptr);
  ASSERT_TRUE(HasControllerConfig(model.m));
  const ControllerSettings s = ReadControllerSettings(model.m, "x.xml");
  EXPECT_EQ(s.object, "ball");
  EXPECT_DOUBLE_EQ(s.rate, 500.0);
  EXPECT_DOUBLE_EQ(s.kp, 100.0);
  EXPECT_DOUBLE_EQ(s.kv, 20.0);
  EXPECT_DOUBLE_EQ(s.trajectory.start, 0.2);
  EXPECT_DOUBLE_EQ(s.trajectory.duration, 1.5);
  EXPECT_DOUBLE_EQ(s.trajectory.translation_W.z(), 0.01);
  EXPECT_DOUBLE_EQ(s.trajectory.axis_B.x(), 1.0);
  EXPECT_NEAR(s.trajectory.angle, M_PI / 2, 1e-15);
  EXPECT_DOUBLE_EQ(s.kappa, 0.2);
  EXPECT_DOUBLE_EQ(s.beta, 0.01);
  EXPECT_EQ(s.internal, InternalForceMode::kZero);
  EXPECT_FALSE(s.warm_start);
  EXPECT_EQ(s.warm_start_order, 1);
  EXPECT_EQ(s.basis, InternalBasis::kBanded);
  EXPECT_EQ(s.delay, CommandDelay::kPeriod);
  EXPECT_FALSE(s.worker);
}

TEST(ControllerSettings, DefaultsNeedOnlyTheObject) {
  TextModel model("object=ball");
  const ControllerSettings s = ReadControllerSettings(model.m, "x.xml");
  EXPECT_DOUBLE_EQ(s.rate, 1000.0);
  EXPECT_EQ(s.internal, InternalForceMode::kOptimize);
  EXPECT_EQ(s.delay, CommandDelay::kNone);  // the thesis's instantaneous loop
  EXPECT_TRUE(s.worker);
  EXPECT_EQ(s.basis, InternalBasis::kOrthonormal);
  EXPECT_TRUE(s.warm_start);
  EXPECT_EQ(s.warm_start_order, 2);  // quadratic
}

TEST(ControllerSettings, ErrorsNameFileElementFieldAndValue) {
  EXPECT_EQ(ErrorOf("rate=100"), "x.xml: biomorph:controller: object: missing (required: the manipulated body's name)");
  const std::string bad_rate = ErrorOf("object=ball rate=-5");
  EXPECT_NE(bad_rate.find("x.xml: biomorph:controller: rate: \"-5\""), std::string::npos) << bad_rate;
  const std::string unknown = ErrorOf("object=ball gain=3");
  EXPECT_NE(unknown.find("gain: \"3\" is not a known key"), std::string::npos) << unknown;
  const std::string vector = ErrorOf("object=ball translation=1,2");
  EXPECT_NE(vector.find("translation: \"1,2\" must be three"), std::string::npos) << vector;
  const std::string mode = ErrorOf("object=ball internal=random");
  EXPECT_NE(mode.find("internal: \"random\" must be optimize or zero"), std::string::npos) << mode;
  const std::string basis = ErrorOf("object=ball basis=sparse");
  EXPECT_NE(basis.find("basis: \"sparse\" must be orthonormal or banded"), std::string::npos) << basis;
  const std::string order = ErrorOf("object=ball warm_start_order=3");
  EXPECT_NE(order.find("warm_start_order: \"3\" must be 0, 1 or 2"), std::string::npos) << order;
  const std::string delay = ErrorOf("object=ball delay=2");
  EXPECT_NE(delay.find("delay: \"2\" must be none or period"), std::string::npos) << delay;
  const std::string worker = ErrorOf("object=ball worker=maybe");
  EXPECT_NE(worker.find("worker"), std::string::npos) << worker;
  const std::string number = ErrorOf("object=ball kp=fast");
  EXPECT_NE(number.find("kp: \"fast\" is not a number"), std::string::npos) << number;
}

// Every number has a documented range (README.md): values that once made a run hang, compute
// nothing or print NaN are refused naming the key, the value and the range.
struct RangeCase {
  const char* sentence;
  const char* data;
  const char* expected;  // a part of the message
};

const RangeCase kRangeCases[] = {
    {"ARateBeyondOneUpdatePerStepWouldHang", "object=ball rate=1e308",
     "rate: \"1e308\" must be in [1, 2000] Hz (1 Hz to one update per timestep)"},
    {"ARateThatNeverUpdates", "object=ball rate=1e-300", "rate: \"1e-300\" must be in [1, 2000] Hz"},
    {"AnAngleOfNoMeaning", "object=ball angle_deg=1e308", "angle_deg: \"1e308\" must be in [-360, 360] deg"},
    {"ANumberBeyondTheLargestDouble", "object=ball kp=1e400", "kp: \"1e400\" is out of range"},
    {"ANegativeDuration", "object=ball duration=-1", "duration: \"-1\" must be in (0, 1e+06] s"},
    {"ATranslationOfAKilometre", "object=ball translation=0,0,1000", "translation: \"0,0,1000\" must have a length"},
    {"AZeroKappa", "object=ball kappa=0", "kappa: \"0\" must be in (0, 1e+06] N"},
    {"TheFiniteDifferenceStepIsNoLongerRead", "object=ball jdot_step=1e-6", "jdot_step: \"1e-6\" is no longer read: J_c' q' is computed in closed form"},
};

void PrintTo(const RangeCase& c, std::ostream* os) { *os << c.sentence; }

class ControllerSettingsRange : public ::testing::TestWithParam<RangeCase> {};

TEST_P(ControllerSettingsRange, IsRefusedNamingKeyValueAndRange) {
  const std::string message = ErrorOf(GetParam().data);
  EXPECT_NE(message.find(std::string("x.xml: biomorph:controller: ") + GetParam().expected), std::string::npos)
      << message;
}

INSTANTIATE_TEST_SUITE_P(Ranges, ControllerSettingsRange, ::testing::ValuesIn(kRangeCases),
                         [](const auto& info) { return std::string(info.param.sentence); });

// Without `rate` the controller updates once per physics step, at most 1 kHz: 500 Hz at MuJoCo's
// default 2 ms, 1 kHz at 1 ms and below; a given rate is kept as given.
struct DefaultRateCase {
  const char* sentence;
  const char* timestep;
  const char* data;
  double rate;
};

const DefaultRateCase kDefaultRateCases[] = {
    {"AtMuJoCosDefaultTimestepOneUpdatePerStep", "0.002", "object=ball", 500.0},
    {"AtThreeMillisecondsOneUpdatePerStep", "0.003", "object=ball", 1.0 / 0.003},
    {"AtOneMillisecondOneKilohertz", "0.001", "object=ball", 1000.0},
    {"BelowOneMillisecondStillOneKilohertz", "0.0002", "object=ball", 1000.0},
    {"AGivenRateIsKept", "0.002", "object=ball rate=250", 250.0},
};

void PrintTo(const DefaultRateCase& c, std::ostream* os) { *os << c.sentence; }

class ControllerDefaultRate : public ::testing::TestWithParam<DefaultRateCase> {};

TEST_P(ControllerDefaultRate, IsOneUpdatePerStepUpToOneKilohertz) {
  mjModel* m = LoadString("rate.xml", BallModel(GetParam().data, GetParam().timestep));
  ASSERT_NE(m, nullptr);
  EXPECT_DOUBLE_EQ(ReadControllerSettings(m, "rate.xml").rate, GetParam().rate);
  mj_deleteModel(m);
}

INSTANTIATE_TEST_SUITE_P(Timesteps, ControllerDefaultRate, ::testing::ValuesIn(kDefaultRateCases),
                         [](const auto& info) { return std::string(info.param.sentence); });

TEST(ControllerSettings, ATimestepLongerThanASecondMustGiveItsRate) {
  mjModel* m = LoadString("slow.xml", BallModel("object=ball", "2"));
  ASSERT_NE(m, nullptr);
  try {
    ReadControllerSettings(m, "slow.xml");
    ADD_FAILURE() << "accepted a default rate below 1 Hz";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("slow.xml: biomorph:controller: rate: \"0.5 (the default, one update per "
                                         "timestep)\" is below 1 Hz"),
              std::string::npos)
        << e.what();
  }
  mj_deleteModel(m);
}

// A custom element meant for biomorph but not named as one of its own is an error with a hint, so
// a misspelling does not silently run without the controller.
struct ElementCase {
  const char* sentence;
  const char* name;
  const char* hint;
};

const ElementCase kElementCases[] = {
    {"AMisspeltControllerElement", "biomorph:controler", "did you mean \"biomorph:controller\"?"},
    {"TheControllerElementInAnotherCase", "Biomorph:Controller", "did you mean \"biomorph:controller\"?"},
    {"AnElementOfTheOldContactSchema", "biomorph:Contact:x", "<extension><plugin plugin=\"biomorph.contact\">"},
    {"AnyOtherBiomorphElement", "biomorph:gains", "the only biomorph custom element is"},
};

void PrintTo(const ElementCase& c, std::ostream* os) { *os << c.sentence; }

class ControllerElementName : public ::testing::TestWithParam<ElementCase> {};

TEST_P(ControllerElementName, IsAnErrorWithAHint) {
  mjModel* m = LoadString("named.xml", BallModel("object=ball", "0.0005", GetParam().name));
  ASSERT_NE(m, nullptr);
  try {
    HasControllerConfig(m, "named.xml");
    ADD_FAILURE() << "accepted " << GetParam().name;
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find(std::string("named.xml: custom element \"") + GetParam().name + "\" is not a biomorph element"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find(GetParam().hint), std::string::npos) << message;
  }
  mj_deleteModel(m);
}

INSTANTIATE_TEST_SUITE_P(Names, ControllerElementName, ::testing::ValuesIn(kElementCases),
                         [](const auto& info) { return std::string(info.param.sentence); });

TEST(HandControllerChecks, UnknownObjectAndNonSquareHandJacobianAreErrors) {
  const std::string path = std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml";
  ModelPtr model = LoadModel(path);
  ControllerSettings s = ReadControllerSettings(model.get(), path);
  s.object = "no_such_body";
  const std::string message = ControllerRefusal(model.get(), s, path);
  EXPECT_NE(message.find("object: \"no_such_body\" is not a body"), std::string::npos) << message;
}

// The HandController's refusal of the model at `path` with the object "ball": its message (a test
// failure, and "", when it takes the model).
std::string RefusalWithObjectBall(const std::string& path) {
  ModelPtr model = LoadModel(path);
  ControllerSettings s;
  s.object = "ball";
  return ControllerRefusal(model.get(), s, path);
}

TEST(HandControllerChecks, NonSquareHandJacobianIsAnError) {
  // A ball rolling on the floor: 4 constrained components, no hand degrees of freedom.
  const std::string message = RefusalWithObjectBall(std::string(BIOMORPH_MODEL_DIR) + "/sphere_plane.xml");
  EXPECT_NE(message.find("non-square hand Jacobian: the contacts constrain 4 components but the hand holding it "
                         "(the moving bodies biomorph contacts join to it) has 0"),
            std::string::npos)
      << message;
}

// Point contacts (type=point, c = 3) at the default hand's fingertips.
std::vector<ConfigOverride> PointTips() {
  std::vector<ConfigOverride> overrides;
  for (const char* finger : {"f1", "f2", "f3"}) {
    const std::string tip = std::string(finger) + "_tip";
    overrides.push_back({tip, "type", "point"});
    overrides.push_back({tip, "stiffness", "5000,0"});
    overrides.push_back({tip, "damping", "7.76,0"});
    overrides.push_back({tip, "preload", "0.310357402,-0.221381058,1.68155623"});
  }
  return overrides;
}

// A C++ caller's settings are checked as the element's are: a warm_start_order the controller
// cannot extrapolate with is refused when the controller is made, naming the field and value.
TEST(HandControllerChecks, AWarmStartOrderBeyondQuadraticIsRefusedWhenTheControllerIsMade) {
  const std::string path = HandModelPath();
  ModelPtr model = LoadModel(path);
  ControllerSettings settings = ReadControllerSettings(model.get(), path);
  settings.warm_start_order = 3;
  try {
    HandController controller(model.get(), settings, path);
    FAIL() << "accepted warm_start_order 3";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("biomorph:controller: warm_start_order: \"3\" must be 0, 1 or 2"), std::string::npos)
        << message;
  }
}

// Each four-DoF-per-bone finger has 18 hand dofs; rolling mcp (4) + hinge pip, dip (5 + 5) + a
// point tip (3) constrain 17: A_h is not square, and the refusal names the point contact.
TEST(HandControllerChecks, PointTipsOnTheDefaultFingersAreRefusedNamingTheContact) {
  const std::string path = HandModelPath();
  ModelPtr model = LoadModel(path, PointTips());
  try {
    HandController controller(model.get(), ReadControllerSettings(model.get(), path), path);
    FAIL() << "accepted a non-square hand Jacobian";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    std::printf("%s\n", message.c_str());
    EXPECT_NE(message.find("biomorph.contact \"f1_tip\": type: \"point\" leaves a non-square hand Jacobian"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("constrain 51 but the hand has 54 degrees of freedom"), std::string::npos) << message;
  }
}

// With the mcp a hinge (5) the finger's contacts constrain 5 + 5 + 5 + 3 = 18 again and the
// controller takes the model (no spin row for the tips: a point contact has no spin moment). But
// three parallel hinges and a point tip leave each finger free to turn about its tip, so A_h is
// singular: the first update fails saying so and leaves the motors alone.
TEST(HandControllerChecks, PointTipsOnPlanarFingersPassTheCountButFailTheUpdateAsSingular) {
  std::vector<ConfigOverride> overrides = PointTips();
  for (const char* finger : {"f1", "f2", "f3"}) {
    const std::string mcp = std::string(finger) + "_mcp";
    overrides.push_back({mcp, "type", "hinge"});
    overrides.push_back({mcp, "preload", "-10.5870918,-0.510016995,37.0080251,0,-0.00491960314"});
  }
  const std::string path = HandModelPath();
  ModelPtr model = LoadModel(path, overrides);
  const mjModel* m = model.get();
  HandController controller(m, ReadControllerSettings(m, path), path);
  const ContactJacobian& layout = controller.update().contact_jacobian();
  ASSERT_EQ(layout.rows(), 54);
  const int tip = Plant(m).ContactIndex("f1_tip");
  EXPECT_EQ(layout.row_count(tip), 3);
  EXPECT_EQ(layout.spin_row(tip), -1);
  EXPECT_EQ(layout.spin_row(Plant(m).ContactIndex("f1_mcp")), layout.row_offset(Plant(m).ContactIndex("f1_mcp")) + 4);
  DataPtr data = MakeData(m);
  mj_forward(m, data.get());
  const std::vector<double> ctrl(data->ctrl, data->ctrl + m->nu);
  controller.Reset(data.get());
  controller.UpdateNow(m, data.get());
  const ControlReport& report = controller.report();
  EXPECT_FALSE(report.ok);
  EXPECT_EQ(report.issue, ControlIssue::kSingularHand) << report.message;
  EXPECT_NE(report.message.find("A_h is singular"), std::string::npos) << report.message;
  EXPECT_EQ(std::vector<double>(data->ctrl, data->ctrl + m->nu), ctrl);
}

TEST(HandControllerChecks, AnRK4ModelIsAnError) {
  // Step runs mj_step1 / mj_step2, which integrate RK4 as Euler.
  int replaced = 0;
  const std::string path = EditedHandModel("rk4", [&replaced](std::string xml) {
    return ReplaceAll(xml, "<option timestep=", "<option integrator=\"RK4\" timestep=", &replaced);
  });
  const RemoveOnExit cleanup{path};
  ASSERT_EQ(replaced, 1);
  ModelPtr model = LoadModel(path);
  try {
    HandController controller(model.get(), ReadControllerSettings(model.get(), path), path);
    FAIL() << "accepted an RK4 model";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("integrator: \"RK4\" cannot run the controller"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace biomorph

namespace biomorph {
namespace {

// The default hand at its initial configuration: the thesis's counts, an exact split of FB, and a
// strictly feasible choice of internal forces (eqs. 2.32-2.48, 3.25-3.36).
TEST(HandInitialDistribution, IsExactAndStrictlyFeasible) {
  HandAtStart hand(HandModelPath());
  const mjModel* m = hand.m;
  mjData* d = hand.d;
  HandController& controller = hand.controller;
  controller.UpdateNow(m, d);
  const ControlReport& r = controller.report();
  ASSERT_TRUE(r.ok) << r.message;
  const ForceDistribution& dist = controller.update().distribution();
  EXPECT_EQ(dist.nv(), 60);
  EXPECT_EQ(dist.s(), 54);  // 3 x (4 + 5 + 5 + 4)
  EXPECT_EQ(dist.r(), 24);
  EXPECT_EQ(dist.gbar_rank(), 60);
  EXPECT_EQ(r.internal_dimension, 54 + 24 - 60);
  // Gbar fbar = FB to round-off, and FB is the computed-torque wrench M qacc + bias.
  const Eigen::VectorXd residual = dist.Gbar() * controller.update().commanded() - controller.update().generalized_force();
  EXPECT_LT(residual.norm(), 1e-9 * controller.update().generalized_force().norm());
  EXPECT_EQ(r.optimizer_status, BarrierStatus::kConverged);
  EXPECT_GT(r.commanded_margin, 0.0) << ToString(r.worst.kind) << " " << r.worst.index;
  // The motor commands reproduce the commanded tensions through the tendon law (eq. 2.31).
  const Plant& plant = controller.plant();
  for (int h = 0; h < plant.num_tendons(); ++h) {
    const TendonModel& t = *plant.tendon(d, h).constants;
    const double q = d->ctrl[m->actuator_ctrladr[controller.update().motor_of(h)]];
    const double tension = t.law.stiffness * (d->ten_length[t.config.tendon] - t.law.rest_length - q) +
                           t.law.damping * d->ten_velocity[t.config.tendon] + t.law.preload;
    EXPECT_NEAR(tension, controller.update().commanded()(54 + h), 1e-9) << t.config.name;
  }
}

}  // namespace
}  // namespace biomorph
