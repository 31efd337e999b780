// The instances' configuration as MuJoCo's compiler sees it: a valid model compiles and its
// instances hold the given (or default) values; every bad key, value, geom, surface or tendon makes
// mj_loadXML fail with an error that names the instance, the key and the value; keys the plugins do
// not declare are rejected by MuJoCo's compiler itself.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/contact_state.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::Substitute;
using test::WriteModel;

// A valid model: a sphere on a plane (contact "c"), a string from the world to the sphere's top
// (tendon "string"), a fixed tendon and two actuators. No geom collides in MuJoCo (the default
// class sets contype = conaffinity = 0). Placeholders: @CONTACT@ (the contact's <config>
// elements), @TENDONS@ (biomorph.tendon instances), @BALLZ@.
const char* kBase = R"(<mujoco model="config_base">
  <compiler angle="radian"/>
  <option timestep="1e-4"/>
  <default><geom contype="0" conaffinity="0"/></default>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01"/>
    <body name="pedestal" pos="0.5 0 0.05"><geom name="post" type="cylinder" size="0.01 0.05"/></body>
    <site name="anchor" pos="0 0 0.2"/>
    <body name="ball" pos="0 0 @BALLZ@">
      <freejoint/>
      <geom name="ball" type="sphere" size="0.02" mass="0.03"/>
      <geom name="rod" type="capsule" size="0.002 0.01" pos="0 0 0.03" mass="0.001"/>
      <site name="top" pos="0 0 0.02"/>
    </body>
    <body name="slider" pos="1 0 0.5">
      <joint name="slide" type="slide" axis="0 0 1"/>
      <geom name="slider" type="box" size="0.01 0.01 0.01" mass="0.01"/>
    </body>
  </worldbody>
  <tendon>
    <spatial name="string"><site site="anchor"/><site site="top"/></spatial>
    <fixed name="fixed"><joint joint="slide" coef="1"/></fixed>
  </tendon>
  <actuator>
    <general name="motor_ok" tendon="string" gainprm="0"/>
    <position name="motor_force" tendon="string" kp="10"/>
  </actuator>
  <extension>
    <plugin plugin="biomorph.contact">
      <instance name="c">@CONTACT@</instance>
    </plugin>
    @TENDONS@
  </extension>
  <custom><text name="biomorph:controller" data="object=ball"/></custom>
</mujoco>
)";

const char* kGoodContact = "geom1=floor geom2=ball stiffness=1e4,0.1";

// "key=value key=value" (values without spaces) as <config> elements.
std::string Configs(const std::string& pairs) {
  std::istringstream in(pairs);
  std::string token, out;
  while (in >> token) {
    const size_t eq = token.find('=');
    out += "<config key=\"" + token.substr(0, eq) + "\" value=\"" + token.substr(eq + 1) + "\"/>";
  }
  return out;
}

// One biomorph.tendon instance per (name, "key=value ...").
std::string Tendons(const std::vector<std::pair<std::string, std::string>>& tendons) {
  if (tendons.empty()) return "";
  std::string out = "<plugin plugin=\"biomorph.tendon\">";
  for (const auto& [name, pairs] : tendons) out += "<instance name=\"" + name + "\">" + Configs(pairs) + "</instance>";
  return out + "</plugin>";
}

struct Scene {
  std::string contact = kGoodContact;
  std::vector<std::pair<std::string, std::string>> tendons;
  std::string ball_z = "0.02";
};

std::string Build(const Scene& s) {
  std::string xml = kBase;
  xml = Substitute(xml, "@CONTACT@", Configs(s.contact));
  xml = Substitute(xml, "@TENDONS@", Tendons(s.tendons));
  xml = Substitute(xml, "@BALLZ@", s.ball_z);
  return xml;
}

// mj_loadXML's error for the scene ("" when it compiles).
std::string LoadError(const std::string& file, const std::string& xml) {
  const std::string path = WriteModel(file, xml);
  char error[4096] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  if (m) {
    mj_deleteModel(m);
    return "";
  }
  EXPECT_NE(error[0], '\0') << "mj_loadXML failed without a message";
  return error;
}

// A compiled valid scene with one mjData, and the plant's view of it.
struct Loaded {
  ModelPtr model;
  DataPtr data;
  explicit Loaded(const std::string& xml, const std::string& file = "valid.xml")
      : model(LoadModel(WriteModel(file, xml))), data(MakeData(model.get())) {}
  Plant plant() const { return Plant(model.get()); }
  const ContactModel& contact(int k = 0) const { return *plant().contact(data.get(), k).constants; }
  const TendonModel& tendon(int j = 0) const { return *plant().tendon(data.get(), j).constants; }
};

TEST(PluginConfig, AValidModelCompilesWithItsDefaults) {
  Scene s;
  s.tendons = {{"string", "stiffness=100 motor=motor_ok tmax=5"}};
  Loaded l(Build(s));
  const mjModel* m = l.model.get();
  const Plant plant = l.plant();
  ASSERT_EQ(plant.num_contacts(), 1);
  ASSERT_EQ(plant.num_tendons(), 1);
  EXPECT_EQ(plant.ContactIndex("c"), 0);
  EXPECT_EQ(plant.ContactIndex("nope"), -1);
  EXPECT_EQ(plant.TendonIndex("string"), 0);
  EXPECT_EQ(plant.TendonIndex("c"), -1);
  // The state MuJoCo keeps: contact_state::kSize numbers per contact, none per tendon.
  EXPECT_EQ(m->plugin_statenum[plant.contact_instance(0)], contact_state::kSize);
  EXPECT_EQ(m->plugin_statenum[plant.tendon_instance(0)], 0);
  EXPECT_EQ(m->npluginstate, contact_state::kSize);
  const ContactConfig& cc = l.contact().config;
  EXPECT_EQ(cc.name, "c");
  EXPECT_EQ(cc.side[0].kind, "plane");
  EXPECT_EQ(cc.side[0].params, std::vector<double>({1.0, 1.0}));  // the plane's half sizes
  EXPECT_EQ(cc.side[1].kind, "sphere");
  EXPECT_DOUBLE_EQ(cc.side[1].params[0], 0.02);
  EXPECT_DOUBLE_EQ(cc.spring.friction, 1.0);
  EXPECT_EQ(cc.spring.type, ContactType::kRolling);
  EXPECT_EQ(cc.spring.d_t, 0.0);
  EXPECT_EQ(cc.spring.preload.norm(), 0.0);
  EXPECT_EQ(cc.fmin, 0.0);
  EXPECT_TRUE(std::isinf(cc.fmax));
  EXPECT_DOUBLE_EQ(cc.tolerance, 1e-4);
  EXPECT_FALSE(cc.spring.unilateral);
  EXPECT_FALSE(cc.spring.slip);
  EXPECT_FALSE(cc.passive_rolling);
  const TendonModel& t = l.tendon();
  EXPECT_EQ(t.config.tendon, mj_name2id(m, mjOBJ_TENDON, "string"));
  EXPECT_EQ(t.config.motor, mj_name2id(m, mjOBJ_ACTUATOR, "motor_ok"));
  EXPECT_DOUBLE_EQ(t.config.tmax, 5.0);
  EXPECT_EQ(t.config.preload, 0.0);
  EXPECT_EQ(t.config.damping, 0.0);
  // rest_length=auto: the length at qpos0 (anchor at z = 0.2, top of the ball at z = 0.04).
  EXPECT_NEAR(t.law.rest_length, 0.16, 1e-12);
  // The contact point: the bottom of the ball. The ball's frame was not given, so the sphere
  // chart is turned to put that point on its equator (u = 0, v = 0), away from the poles.
  const ContactModel& c = l.contact();
  EXPECT_LT(c.initial_gap, 1e-12);
  EXPECT_NEAR(c.eta0.alpha_o(0), 0.0, 1e-9);
  EXPECT_NEAR(c.eta0.alpha_o(1), 0.0, 1e-9);
  const Mat3 R_G_S = cc.side[1].X_G_S.linear();
  EXPECT_LT((R_G_S.col(0) - Vec3(0, 0, -1)).norm(), 1e-9);  // chart point (0, 0) at the bottom
  EXPECT_NEAR(R_G_S.determinant(), 1.0, 1e-12);
}

TEST(PluginConfig, EveryKeyIsRead) {
  Scene s;
  s.contact =
      "geom1=floor geom2=ball surface2=sphere params2=0.02 pos2=0,0,0 "
      "quat2=0.5,-0.5,-0.5,-0.5 type=rolling stiffness=1e4,0.1 damping=2,0.001 "
      "preload=0.1,0,0.5,0.01 friction=0.7 fmin=0.1 fmax=20 unilateral=true slip=true "
      "passive_rolling=true tolerance=1e-3";
  s.tendons = {{"string", "stiffness=100 rest_length=0.15 preload=0.5 damping=0.2 tmin=0.1 tmax=inf"}};
  Loaded l(Build(s), "all_keys.xml");
  const ContactConfig& cc = l.contact().config;
  EXPECT_DOUBLE_EQ(cc.spring.mu_t, 1e4);
  EXPECT_DOUBLE_EQ(cc.spring.mu_r, 0.1);
  EXPECT_DOUBLE_EQ(cc.spring.d_t, 2.0);
  EXPECT_DOUBLE_EQ(cc.spring.d_r, 0.001);
  EXPECT_DOUBLE_EQ(cc.spring.preload(0), 0.1);
  EXPECT_DOUBLE_EQ(cc.spring.preload(2), 0.5);
  EXPECT_DOUBLE_EQ(cc.spring.preload(5), 0.01);
  EXPECT_DOUBLE_EQ(cc.spring.friction, 0.7);
  EXPECT_DOUBLE_EQ(cc.fmin, 0.1);
  EXPECT_DOUBLE_EQ(cc.fmax, 20.0);
  EXPECT_TRUE(cc.spring.unilateral);
  EXPECT_TRUE(cc.spring.slip);
  EXPECT_TRUE(cc.passive_rolling);
  EXPECT_DOUBLE_EQ(cc.tolerance, 1e-3);
  // quat2 turns the chart's pole axis onto the geom's y axis: the bottom is on the equator.
  EXPECT_NEAR(l.contact().eta0.alpha_o(1), 0.0, 1e-9);
  const TendonModel& t = l.tendon();
  EXPECT_DOUBLE_EQ(t.law.rest_length, 0.15);
  EXPECT_DOUBLE_EQ(t.config.preload, 0.5);
  EXPECT_DOUBLE_EQ(t.config.damping, 0.2);
  EXPECT_DOUBLE_EQ(t.config.tmin, 0.1);
  EXPECT_TRUE(std::isinf(t.config.tmax));
  EXPECT_EQ(t.config.motor, -1);
}

TEST(PluginConfig, GivenInitialCoordinatesAreKept) {
  Scene s;
  // The ball's frame faces the floor so that the frames' own angle is -pi/2 here; a given psi is
  // kept within the 0.01 rad it may differ from it.
  s.contact = "geom1=floor geom2=ball alpha1=0,0 psi=-1.5658 stiffness=1e4,0.1";
  Loaded l(Build(s), "given_coordinates.xml");
  const ContactModel& c = l.contact();
  EXPECT_TRUE(c.config.has_alpha[0]);
  EXPECT_FALSE(c.config.has_alpha[1]);
  EXPECT_EQ(c.eta0.alpha_f, Vec2(0, 0));
  EXPECT_EQ(c.eta0.psi, -1.5658);
  EXPECT_LT(c.initial_gap, 1e-12);
}

TEST(PluginConfig, HingePreloadOrderAndAxis) {
  Scene s;
  s.contact = "geom1=floor geom2=ball type=hinge hinge_axis=x stiffness=1e4,0.1 preload=1,2,3,4,5 tolerance=1e-3";
  // A sphere on a plane has a regular relative curvature: a hinge is allowed (it just blocks more).
  Loaded l(Build(s), "hinge_keys.xml");
  const ContactConfig& cc = l.contact().config;
  EXPECT_EQ(cc.spring.hinge_axis, 0);
  // (f_x, f_y, f_z, m_blocked, m_z): rolling about x blocks the rotation about y.
  EXPECT_DOUBLE_EQ(cc.spring.preload(0), 1.0);
  EXPECT_DOUBLE_EQ(cc.spring.preload(1), 2.0);
  EXPECT_DOUBLE_EQ(cc.spring.preload(2), 3.0);
  EXPECT_DOUBLE_EQ(cc.spring.preload(3), 0.0);
  EXPECT_DOUBLE_EQ(cc.spring.preload(4), 4.0);
  EXPECT_DOUBLE_EQ(cc.spring.preload(5), 5.0);
}

TEST(PluginConfig, PointContactPreloadAndKinematics) {
  Scene s;
  s.contact = "geom1=floor geom2=ball type=point stiffness=1e4,0 damping=2,0 preload=1,2,3";
  Loaded l(Build(s), "point_keys.xml");
  const ContactModel& c = l.contact();
  EXPECT_EQ(c.config.spring.type, ContactType::kPoint);
  EXPECT_EQ(c.config.spring.preload, (Vec6() << 1, 2, 3, 0, 0, 0).finished());
  EXPECT_EQ(c.montana.motion, ContactMotion::kRollingSpin);  // psi follows the spin
}

TEST(PluginConfig, TheDefaultSurfaceOfASpheroidTurnsItsAxisOntoZ) {
  // An ellipsoid geom with sizes (c, a, a): revolution axis x.
  const std::string xml = R"(<mujoco>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01" contype="0" conaffinity="0"/>
    <body name="egg" pos="0 0 0.015"><freejoint/>
      <geom name="egg" type="ellipsoid" size="0.025 0.015 0.015" contype="0" conaffinity="0"/></body>
  </worldbody>
  <extension><plugin plugin="biomorph.contact"><instance name="e">
    <config key="geom1" value="floor"/><config key="geom2" value="egg"/><config key="stiffness" value="1e4,0.1"/>
  </instance></plugin></extension>
</mujoco>)";
  Loaded l(xml, "spheroid_x.xml");
  const ContactModel& c = l.contact();
  EXPECT_EQ(c.config.side[1].kind, "ellipsoid");
  EXPECT_DOUBLE_EQ(c.config.side[1].params[0], 0.015);  // equatorial radius
  EXPECT_DOUBLE_EQ(c.config.side[1].params[1], 0.025);  // polar semi-axis
  // The surface frame's z axis is the geom's x axis.
  EXPECT_LT((c.config.side[1].X_G_S.linear().col(2) - Vec3::UnitX()).norm(), 1e-15);
  EXPECT_LT(c.initial_gap, 1e-9);
}

// ---- Bad configurations: mj_loadXML fails, naming the instance, the key and the value ----------

struct BadCase {
  const char* sentence;  // the test's name
  Scene scene;
  const char* instance;  // how the message names the instance
  const char* key;
  const char* value;     // as quoted in the message
  const char* problem;   // a part of the explanation
};

Scene Contact(const std::string& config) {
  Scene s;
  s.contact = config;
  return s;
}
Scene Tendon(const std::string& name, const std::string& config) {
  Scene s;
  s.tendons = {{name, config}};
  return s;
}
Scene BallAt(const std::string& z, const std::string& config = kGoodContact) {
  Scene s = Contact(config);
  s.ball_z = z;
  return s;
}

const char* kContact = "biomorph.contact \"c\"";

const BadCase kBadCases[] = {
    {"UnknownGeom", Contact("geom1=floor geom2=nosuchgeom stiffness=1e4,0.1"), kContact, "geom2", "\"nosuchgeom\"",
     "is not a geom"},
    {"MissingGeom", Contact("geom2=ball stiffness=1e4,0.1"), kContact, "geom1", "missing", "name of a geom"},
    {"UnknownSurfaceKind", Contact("geom1=floor geom2=ball surface2=torus params2=0.02 stiffness=1e4,0.1"), kContact,
     "surface2", "\"torus\"", "is not a surface kind"},
    {"MissingStiffness", Contact("geom1=floor geom2=ball damping=1,0"), kContact, "stiffness", "missing", "mu_t,mu_r"},
    {"NegativeStiffness", Contact("geom1=floor geom2=ball stiffness=-3,0.1"), kContact, "stiffness", "\"-3,0.1\"",
     "must be non-negative"},
    {"NegativeDamping", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 damping=1,-1"), kContact, "damping",
     "\"1,-1\"", "must be non-negative"},
    {"NegativeRadius", Contact("geom1=floor geom2=ball surface2=sphere params2=-0.02 stiffness=1e4,0.1"), kContact,
     "params2", "\"-0.02\"", "is invalid"},
    {"ZeroRadius", Contact("geom1=floor geom2=ball surface2=sphere params2=0 stiffness=1e4,0.1"), kContact, "params2",
     "\"0\"", "is invalid"},
    {"NotANumber", Contact("geom1=floor geom2=ball stiffness=1e4,abc"), kContact, "stiffness", "\"1e4,abc\"",
     "is not a number"},
    {"NaN", Contact("geom1=floor geom2=ball stiffness=1e4,nan"), kContact, "stiffness", "\"1e4,nan\"",
     "is not a number"},
    {"InfiniteStiffness", Contact("geom1=floor geom2=ball stiffness=inf,1"), kContact, "stiffness", "\"inf,1\"",
     "must be finite"},
    {"ShortVector", Contact("geom1=floor geom2=ball stiffness=1e4"), kContact, "stiffness", "\"1e4\"",
     "two numbers"},
    {"BadHingeAxis", Contact("geom1=floor geom2=ball type=hinge hinge_axis=z stiffness=1e4,0.1"), kContact,
     "hinge_axis", "\"z\"", "must be x or y"},
    {"BadType", Contact("geom1=floor geom2=ball type=slider stiffness=1e4,0.1"), kContact, "type", "\"slider\"",
     "must be rolling, hinge or point"},
    {"RotationalStiffnessOnAPointContact", Contact("geom1=floor geom2=ball type=point stiffness=1e4,0.1"), kContact,
     "stiffness", "\"1e4,0.1\"", "must have mu_r = 0 for type=point"},
    {"RotationalDampingOnAPointContact", Contact("geom1=floor geom2=ball type=point stiffness=1e4,0 damping=2,1e-4"),
     kContact, "damping", "\"2,1e-4\"", "must have d_r = 0 for type=point"},
    {"SpinPreloadOnAPointContact", Contact("geom1=floor geom2=ball type=point stiffness=1e4,0 preload=1,2,3,4"),
     kContact, "preload", "\"1,2,3,4\"", "3 numbers (f_x,f_y,f_z)"},
    {"HingeAxisOnAPointContact", Contact("geom1=floor geom2=ball type=point hinge_axis=x stiffness=1e4,0"), kContact,
     "hinge_axis", "\"x\"", "only for type=hinge"},
    {"HingeAxisOnARollingContact", Contact("geom1=floor geom2=ball hinge_axis=x stiffness=1e4,0.1"), kContact,
     "hinge_axis", "\"x\"", "only for type=hinge"},
    {"BadBool", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 unilateral=yes"), kContact, "unilateral", "\"yes\"",
     "must be true or false"},
    {"BadSlip", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 slip=1"), kContact, "slip", "\"1\"",
     "must be true or false"},
    {"BadPassiveRolling", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 passive_rolling=on"), kContact,
     "passive_rolling", "\"on\"", "must be true or false"},
    {"ShortPreload", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 preload=1,2"), kContact, "preload", "\"1,2\"",
     "4 numbers"},
    {"ShortHingePreload", Contact("geom1=floor geom2=ball type=hinge stiffness=1e4,0.1 preload=1,2,3,4"), kContact,
     "preload", "\"1,2,3,4\"", "5 numbers"},
    {"ZeroQuaternion", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 quat2=0,0,0,0"), kContact, "quat2",
     "\"0,0,0,0\"", "non-zero quaternion"},
    {"ShortPosition", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 pos1=0,0"), kContact, "pos1", "\"0,0\"",
     "three numbers"},
    {"NegativeFriction", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 friction=-0.5"), kContact, "friction",
     "\"-0.5\"", "must be non-negative"},
    {"FmaxBelowFmin", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 fmin=2 fmax=1"), kContact, "fmax", "\"1\"",
     "must not be below fmin"},
    {"ZeroTolerance", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 tolerance=0"), kContact, "tolerance", "\"0\"",
     "must be positive"},
    {"ACapsuleHasNoDefaultSurface", Contact("geom1=floor geom2=rod stiffness=1e4,0.1"), kContact, "geom2", "\"rod\"",
     "has no default surface"},
    {"TheSameGeomTwice", Contact("geom1=floor geom2=floor stiffness=1e4,0.1"), kContact, "geom2", "\"floor\"",
     "is the same as geom1"},
    {"GeomsOfOneBody", Contact("geom1=ball geom2=rod surface2=sphere params2=0.002 stiffness=1e4,0.1"), kContact,
     "geom2", "\"rod\"", "same body"},
    {"BothGeomsFixedToTheWorld", Contact("geom1=floor geom2=post stiffness=1e4,0.1"), kContact, "geom2", "\"post\"",
     "both fixed to the world"},
    {"ASaddleWithoutParameters", Contact("geom1=floor geom2=ball surface2=saddle stiffness=1e4,0.1"), kContact,
     "params2", "missing", "saddle parameters"},
    {"BodiesApartAtTheInitialPose", BallAt("0.03"), kContact, "tolerance", "\"0.0001\"", "0.01 m apart"},
    {"GivenCoordinatesApartFromTheTouchingPoint",
     Contact("geom1=floor geom2=ball alpha1=0.1,0 alpha2=0,0 stiffness=1e4,0.1"), kContact, "tolerance",
     "\"0.0001\"", "m apart"},
    {"APsiApartFromThePose", Contact("geom1=floor geom2=ball psi=-1.55 stiffness=1e4,0.1"), kContact, "psi",
     "\"-1.55\"", "does not match the initial pose: the contact frames' angle there is -1.5708 rad"},
    {"AnFmaxBeyondTheLargestDouble", Contact("geom1=floor geom2=ball stiffness=1e4,0.1 fmax=1e400"), kContact, "fmax",
     "\"1e400\"", "is out of range"},
    {"UnknownTendon", Tendon("nosuchtendon", "stiffness=100"), "biomorph.tendon \"nosuchtendon\"", "name",
     "\"nosuchtendon\"", "is not a tendon"},
    {"AFixedTendon", Tendon("fixed", "stiffness=100"), "biomorph.tendon \"fixed\"", "name", "\"fixed\"",
     "fixed tendon"},
    {"MissingTendonStiffness", Tendon("string", "preload=1"), "biomorph.tendon \"string\"", "stiffness", "missing",
     "k_t"},
    {"NegativeTendonStiffness", Tendon("string", "stiffness=-5"), "biomorph.tendon \"string\"", "stiffness", "\"-5\"",
     "must be non-negative"},
    {"NonPositiveRestLength", Tendon("string", "stiffness=5 rest_length=0"), "biomorph.tendon \"string\"",
     "rest_length", "\"0\"", "must be positive or auto"},
    {"TmaxBelowTmin", Tendon("string", "stiffness=5 tmin=3 tmax=2"), "biomorph.tendon \"string\"", "tmax", "\"2\"",
     "must not be below tmin"},
    {"AMotorThatProducesForce", Tendon("string", "stiffness=100 motor=motor_force"), "biomorph.tendon \"string\"",
     "motor", "\"motor_force\"", "would produce MuJoCo force"},
    {"UnknownMotor", Tendon("string", "stiffness=100 motor=nosuchmotor"), "biomorph.tendon \"string\"", "motor",
     "\"nosuchmotor\"", "is not an actuator"},
};

TEST(PluginConfig, AMegabyteValueIsShownByItsStartAndLength) {
  const std::string huge(1000000, '7');
  const std::string message =
      LoadError("huge_value.xml", Build(Contact("geom1=floor geom2=ball stiffness=1e4,0.1 fmax=" + huge)));
  EXPECT_NE(message.find("fmax: \"7777777"), std::string::npos) << message.substr(0, 300);
  EXPECT_NE(message.find("(1000000 characters)"), std::string::npos) << message.substr(0, 300);
  EXPECT_LT(message.size(), 600u);
}

// How gtest names a case in its output (instead of its bytes).
void PrintTo(const BadCase& c, std::ostream* os) { *os << c.sentence; }

class PluginConfigError : public ::testing::TestWithParam<BadCase> {};

TEST_P(PluginConfigError, FailsTheLoadNamingInstanceKeyAndValue) {
  const BadCase& c = GetParam();
  const std::string message = LoadError(std::string(c.sentence) + ".xml", Build(c.scene));
  ASSERT_NE(message, "") << "the model compiled";
  EXPECT_NE(message.find(c.instance), std::string::npos) << message;
  EXPECT_NE(message.find(std::string(c.key) + ":"), std::string::npos) << message;
  EXPECT_NE(message.find(c.value), std::string::npos) << message;
  EXPECT_NE(message.find(c.problem), std::string::npos) << message;
}

INSTANTIATE_TEST_SUITE_P(BadConfigurations, PluginConfigError, ::testing::ValuesIn(kBadCases),
                         [](const ::testing::TestParamInfo<BadCase>& info) { return info.param.sentence; });

// The same errors through LoadModel: a ConfigError that adds the file.
TEST(PluginConfigLoadModel, ABadConfigurationThrowsAConfigErrorNamingTheFile) {
  const std::string path = WriteModel("negative_stiffness.xml", Build(Contact("geom1=floor geom2=ball stiffness=-3,0.1")));
  try {
    LoadModel(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("negative_stiffness.xml"), std::string::npos) << message;
    EXPECT_NE(message.find("biomorph.contact \"c\": stiffness: \"-3,0.1\" must be non-negative"), std::string::npos)
        << message;
  }
}

TEST(PluginConfigLoadModel, MuJoCosOwnLoadErrorsAreWrapped) {
  const std::string path = WriteModel("broken.xml", "<mujoco><worldbody><geom type=\"nosuch\"/>");
  try {
    LoadModel(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.xml"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadModel(::testing::TempDir() + "/does_not_exist.xml"), ConfigError);
}

// Keys the plugins do not declare (their mjpPlugin attributes) are MuJoCo's compiler's error.
TEST(PluginConfigMuJoCo, AnUndeclaredContactKeyIsRejectedByMuJoCosCompiler) {
  const std::string message =
      LoadError("unknown_key.xml", Build(Contact(std::string(kGoodContact) + " stifness=3")));
  EXPECT_NE(message.find("stifness"), std::string::npos) << message;
  EXPECT_NE(message.find("biomorph.contact"), std::string::npos) << message;
}

TEST(PluginConfigMuJoCo, AnUndeclaredTendonKeyIsRejectedByMuJoCosCompiler) {
  const std::string message = LoadError("unknown_tendon_key.xml", Build(Tendon("string", "stiffness=1 length=2")));
  EXPECT_NE(message.find("length"), std::string::npos) << message;
  EXPECT_NE(message.find("biomorph.tendon"), std::string::npos) << message;
}

TEST(PluginConfigMuJoCo, AKeyGivenTwiceIsRejectedByMuJoCosParser) {
  const std::string message =
      LoadError("twice.xml", Build(Contact(std::string(kGoodContact) + " stiffness=1,1")));
  EXPECT_NE(message.find("stiffness"), std::string::npos) << message;
}

TEST(PluginConfigMuJoCo, AMisspeltPluginNameIsRejectedByMuJoCosParser) {
  std::string xml = Substitute(Build(Scene()), "plugin=\"biomorph.contact\"", "plugin=\"biomorph.contacts\"");
  const std::string message = LoadError("misspelt_plugin.xml", xml);
  EXPECT_NE(message.find("biomorph.contacts"), std::string::npos) << message;
  // An instance without a name is MuJoCo's error too.
  xml = Substitute(Build(Scene()), "<instance name=\"c\">", "<instance>");
  EXPECT_NE(LoadError("nameless_instance.xml", xml).find("name"), std::string::npos);
}

TEST(PluginConfigMuJoCo, OtherPartsCustomElementsAreLeftAlone) {
  // kBase carries the controller's <custom><text name="biomorph:controller">.
  EXPECT_EQ(LoadError("controller_element.xml", Build(Scene())), "");
}

// A cylinder lying on a plane: K1 + K~2 = diag(1/R, 0) is singular; a rolling (2-DoF) contact
// cannot use it, a hinge can.
TEST(PluginConfigGeometry, ASingularRelativeCurvatureNeedsAHinge) {
  const std::string xml = R"(<mujoco>
  <compiler angle="radian"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01" contype="0" conaffinity="0"/>
    <body name="roller" pos="0 0 0.01" quat="0.7071067811865476 0.7071067811865476 0 0"><freejoint/>
      <geom name="roller" type="cylinder" size="0.01 0.02" contype="0" conaffinity="0"/></body>
  </worldbody>
  <extension><plugin plugin="biomorph.contact"><instance name="roll">
    <config key="geom1" value="floor"/><config key="geom2" value="roller"/><config key="stiffness" value="1e4,0.1"/>
    @TYPE@
  </instance></plugin></extension>
</mujoco>)";
  const std::string message = LoadError("singular_curvature.xml", Substitute(xml, "@TYPE@", ""));
  EXPECT_NE(message.find("biomorph.contact \"roll\": type: \"rolling\""), std::string::npos) << message;
  EXPECT_NE(message.find("singular relative curvature"), std::string::npos) << message;
  EXPECT_NE(message.find("type=hinge"), std::string::npos) << message;
  // A point contact rolls in two directions too: the same error, naming its type.
  const std::string point = LoadError("singular_curvature_point.xml",
                                      Substitute(Substitute(xml, "1e4,0.1", "1e4,0"), "@TYPE@",
                                                 "<config key=\"type\" value=\"point\"/>"));
  EXPECT_NE(point.find("biomorph.contact \"roll\": type: \"point\""), std::string::npos) << point;
  EXPECT_NE(point.find("singular relative curvature"), std::string::npos) << point;
  EXPECT_EQ(LoadError("singular_curvature_hinge.xml",
                      Substitute(xml, "@TYPE@", "<config key=\"type\" value=\"hinge\"/>")),
            "");
}

// The plugin owns its geom pairs: a pair MuJoCo would collide too is a load error that says how
// to exclude it, and the same model with the pair excluded compiles.
TEST(PluginConfigGeometry, AContactWhosePairMuJoCoAlsoCollidesFails) {
  std::string xml = Substitute(Build(Scene()), "<geom name=\"ball\" type=\"sphere\"",
                               "<geom name=\"ball\" contype=\"1\" conaffinity=\"1\" type=\"sphere\"");
  xml = Substitute(xml, "<geom name=\"floor\" type=\"plane\"",
                   "<geom name=\"floor\" contype=\"1\" conaffinity=\"1\" type=\"plane\"");
  const std::string message = LoadError("collided.xml", xml);
  EXPECT_NE(message.find("biomorph.contact \"c\": geom2: \"ball\""), std::string::npos) << message;
  EXPECT_NE(message.find("also collided by MuJoCo"), std::string::npos) << message;
  EXPECT_NE(message.find("<exclude"), std::string::npos) << message;
  xml = Substitute(xml, "</worldbody>", "</worldbody><contact><exclude body1=\"world\" body2=\"ball\"/></contact>");
  EXPECT_EQ(LoadError("collided_excluded.xml", xml), "");
}

TEST(PluginConfigGeometry, TwoContactsOnTheSameGeomPairFail) {
  std::string xml = Build(Scene());
  xml = Substitute(xml, "</instance>",
                   "</instance><instance name=\"again\">" + Configs("geom1=ball geom2=floor stiffness=1,1") +
                       "</instance>");
  const std::string message = LoadError("same_pair.xml", xml);
  EXPECT_NE(message.find("biomorph.contact \"again\": geom2: \"floor\""), std::string::npos) << message;
  EXPECT_NE(message.find("pairs the same geoms as biomorph.contact \"c\""), std::string::npos) << message;
}

}  // namespace
}  // namespace biomorph
