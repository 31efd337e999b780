// The MJCF configuration reader and Attach's validation: every bad configuration gives a
// ConfigError naming the model file, the field and the value; nothing crashes.
#include <gtest/gtest.h>

#include <string>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/plugin.h"
#include "plugin/mujoco/state_layout.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::Substitute;
using test::WriteModel;

// A valid model: a sphere on a plane (contact "c"), a string from the world to the sphere's top
// (tendon "string"), a fixed tendon and two actuators. Placeholders: @NUSERDATA@, @CONTACT@,
// @TENDONS@, @BALLZ@.
const char* kBase = R"(<mujoco model="config_base">
  <compiler angle="radian"/>
  <option timestep="1e-4"/>
  <size nuserdata="@NUSERDATA@"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01"/>
    <geom name="post" type="cylinder" size="0.01 0.05" pos="0.5 0 0.05"/>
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
  <custom>
    <text name="biomorph:contact:c" data="@CONTACT@"/>
    @TENDONS@
  </custom>
</mujoco>
)";

const char* kGoodContact = "geom1=floor geom2=ball stiffness=1e4,0.1";

struct Case {
  std::string contact = kGoodContact;
  std::string tendons;
  std::string nuserdata = "200";
  std::string ball_z = "0.02";
};

std::string Build(const Case& c) {
  std::string xml = kBase;
  xml = Substitute(xml, "@NUSERDATA@", c.nuserdata);
  xml = Substitute(xml, "@CONTACT@", c.contact);
  xml = Substitute(xml, "@TENDONS@", c.tendons);
  xml = Substitute(xml, "@BALLZ@", c.ball_z);
  return xml;
}

// Loads the case with the plugin and returns the ConfigError message ("" if none was thrown).
std::string ErrorOf(const std::string& file, const Case& c) {
  const std::string path = WriteModel(file, Build(c));
  try {
    ModelPtr model = LoadModel(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// The message names the model file, the field and the value.
void ExpectNames(const std::string& message, const std::string& file, const std::string& field,
                 const std::string& value) {
  EXPECT_NE(message.find(file), std::string::npos) << message;
  EXPECT_NE(message.find(field), std::string::npos) << message;
  EXPECT_NE(message.find(value), std::string::npos) << message;
}

TEST(PluginConfig, ValidModelAttaches) {
  Case c;
  c.tendons = R"(<text name="biomorph:tendon:string" data="stiffness=100 motor=motor_ok tmax=5"/>)";
  const std::string path = WriteModel("valid.xml", Build(c));
  ModelPtr model = LoadModel(path);
  const PluginInstance* p = FindInstance(model.get());
  ASSERT_NE(p, nullptr);
  ASSERT_EQ(p->contacts.size(), 1u);
  ASSERT_EQ(p->tendons.size(), 1u);
  EXPECT_EQ(p->ContactIndex("c"), 0);
  EXPECT_EQ(p->ContactIndex("nope"), -1);
  EXPECT_EQ(p->TendonIndex("string"), 0);
  EXPECT_EQ(RequiredUserdata(model.get()), layout::Required(1, 1));
  EXPECT_EQ(p->userdata_size, 4 + 38 + 4);
  const ContactConfig& cc = p->contacts[0].config;
  EXPECT_EQ(cc.side[0].kind, "plane");
  EXPECT_EQ(cc.side[1].kind, "sphere");
  EXPECT_DOUBLE_EQ(cc.side[1].params[0], 0.02);
  EXPECT_DOUBLE_EQ(cc.spring.friction, 1.0);
  EXPECT_EQ(cc.spring.type, ContactType::kRolling);
  EXPECT_FALSE(cc.spring.unilateral);
  EXPECT_FALSE(cc.spring.slip);
  EXPECT_EQ(p->tendons[0].config.motor, mj_name2id(model.get(), mjOBJ_ACTUATOR, "motor_ok"));
  EXPECT_DOUBLE_EQ(p->tendons[0].config.tmax, 5.0);
  // rest_length=auto: the length at qpos0 (anchor at z = 0.2, top of the ball at z = 0.04).
  EXPECT_NEAR(p->tendons[0].law.rest_length, 0.16, 1e-12);
  // The contact point: the bottom of the ball. The ball's frame was not given, so the sphere
  // chart is turned to put that point on its equator (u = 0, v = 0), away from the poles.
  EXPECT_LT(p->contacts[0].initial_gap, 1e-12);
  EXPECT_NEAR(p->contacts[0].eta0.alpha_o(0), 0.0, 1e-9);
  EXPECT_NEAR(p->contacts[0].eta0.alpha_o(1), 0.0, 1e-9);
  const Mat3 R_G_S = cc.side[1].X_G_S.linear();
  EXPECT_LT((R_G_S.col(0) - Vec3(0, 0, -1)).norm(), 1e-9);  // chart point (0, 0) at the bottom
  EXPECT_NEAR(R_G_S.determinant(), 1.0, 1e-12);
}

TEST(PluginConfig, AllKeysParse) {
  Case c;
  c.contact =
      "geom1=floor geom2=ball surface2=sphere params2=0.02 pos2=0,0,0 "
      "quat2=0.5,-0.5,-0.5,-0.5 type=rolling stiffness=1e4,0.1 damping=2,0.001 "
      "preload=0.1,0,0.5,0.01 friction=0.7 fmin=0.1 fmax=20 unilateral=true slip=true "
      "tolerance=1e-3";
  c.tendons = R"(<text name="biomorph:tendon:string" data="stiffness=100 rest_length=0.15 preload=0.5 damping=0.2 tmin=0.1 tmax=inf"/>)";
  const std::string path = WriteModel("all_keys.xml", Build(c));
  ModelPtr model = LoadModel(path);
  const PluginInstance& p = *FindInstance(model.get());
  const ContactConfig& cc = p.contacts[0].config;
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
  EXPECT_DOUBLE_EQ(cc.tolerance, 1e-3);
  // quat2 turns the chart's pole axis onto the geom's y axis: the bottom is on the equator.
  EXPECT_NEAR(p.contacts[0].eta0.alpha_o(1), 0.0, 1e-9);
  const TendonConfig& t = p.tendons[0].config;
  EXPECT_DOUBLE_EQ(p.tendons[0].law.rest_length, 0.15);
  EXPECT_DOUBLE_EQ(t.preload, 0.5);
  EXPECT_DOUBLE_EQ(t.damping, 0.2);
  EXPECT_DOUBLE_EQ(t.tmin, 0.1);
  EXPECT_TRUE(std::isinf(t.tmax));
  EXPECT_EQ(t.motor, -1);
}

TEST(PluginConfig, HingePreloadOrderAndAxis) {
  Case c;
  c.contact =
      "geom1=floor geom2=ball type=hinge hinge_axis=x stiffness=1e4,0.1 preload=1,2,3,4,5 "
      "tolerance=1e-3";
  const std::string path = WriteModel("hinge_keys.xml", Build(c));
  // A sphere on a plane has a regular relative curvature: a hinge is allowed (it just blocks more).
  ModelPtr model = LoadModel(path);
  const ContactConfig& cc = FindInstance(model.get())->contacts[0].config;
  EXPECT_EQ(cc.spring.hinge_axis, 0);
  // (f_x, f_y, f_z, m_blocked, m_z): rolling about x blocks the rotation about y.
  EXPECT_DOUBLE_EQ(cc.spring.preload(3), 0.0);
  EXPECT_DOUBLE_EQ(cc.spring.preload(4), 4.0);
  EXPECT_DOUBLE_EQ(cc.spring.preload(5), 5.0);
}

TEST(PluginConfig, DefaultSurfaceOfASpheroidTurnsItsAxisOntoZ) {
  // An ellipsoid geom with sizes (c, a, a): revolution axis x.
  const std::string xml = R"(<mujoco>
  <size nuserdata="42"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01"/>
    <body name="egg" pos="0 0 0.015"><freejoint/>
      <geom name="egg" type="ellipsoid" size="0.025 0.015 0.015"/></body>
  </worldbody>
  <custom><text name="biomorph:contact:e" data="geom1=floor geom2=egg stiffness=1e4,0.1"/></custom>
</mujoco>)";
  ModelPtr model = LoadModel(WriteModel("spheroid_x.xml", xml));
  const ContactInstance& c = FindInstance(model.get())->contacts[0];
  EXPECT_EQ(c.config.side[1].kind, "ellipsoid");
  EXPECT_DOUBLE_EQ(c.config.side[1].params[0], 0.015);  // equatorial radius
  EXPECT_DOUBLE_EQ(c.config.side[1].params[1], 0.025);  // polar semi-axis
  // The surface frame's z axis is the geom's x axis.
  EXPECT_LT((c.config.side[1].X_G_S.linear().col(2) - Vec3::UnitX()).norm(), 1e-15);
  EXPECT_LT(c.initial_gap, 1e-9);
}

// ---- Bad configurations, each with its own test -------------------------------------------

TEST(PluginConfigError, UnknownGeomName) {
  Case c;
  c.contact = "geom1=floor geom2=nosuchgeom stiffness=1e4,0.1";
  const std::string message = ErrorOf("unknown_geom.xml", c);
  ExpectNames(message, "unknown_geom.xml", "geom2", "\"nosuchgeom\"");
  EXPECT_NE(message.find("biomorph:contact:c"), std::string::npos) << message;
}

TEST(PluginConfigError, UnknownTendonName) {
  Case c;
  c.tendons = R"(<text name="biomorph:tendon:nosuchtendon" data="stiffness=100"/>)";
  const std::string message = ErrorOf("unknown_tendon.xml", c);
  ExpectNames(message, "unknown_tendon.xml", "biomorph:tendon:nosuchtendon", "\"nosuchtendon\"");
  EXPECT_NE(message.find("not a tendon"), std::string::npos) << message;
}

TEST(PluginConfigError, UnknownSurfaceKind) {
  Case c;
  c.contact = "geom1=floor geom2=ball surface2=torus params2=0.02 stiffness=1e4,0.1";
  ExpectNames(ErrorOf("unknown_surface.xml", c), "unknown_surface.xml", "surface2", "\"torus\"");
}

TEST(PluginConfigError, MissingStiffness) {
  Case c;
  c.contact = "geom1=floor geom2=ball damping=1,0";
  const std::string message = ErrorOf("missing_stiffness.xml", c);
  ExpectNames(message, "missing_stiffness.xml", "stiffness", "missing");
}

TEST(PluginConfigError, NegativeStiffness) {
  Case c;
  c.contact = "geom1=floor geom2=ball stiffness=-3,0.1";
  const std::string message = ErrorOf("negative_stiffness.xml", c);
  ExpectNames(message, "negative_stiffness.xml", "stiffness", "\"-3,0.1\"");
  EXPECT_NE(message.find("non-negative"), std::string::npos) << message;
}

TEST(PluginConfigError, MissingTendonStiffness) {
  Case c;
  c.tendons = R"(<text name="biomorph:tendon:string" data="preload=1"/>)";
  ExpectNames(ErrorOf("missing_tendon_stiffness.xml", c), "missing_tendon_stiffness.xml",
              "stiffness", "missing");
}

TEST(PluginConfigError, NegativeTendonStiffness) {
  Case c;
  c.tendons = R"(<text name="biomorph:tendon:string" data="stiffness=-5"/>)";
  ExpectNames(ErrorOf("negative_tendon_stiffness.xml", c), "negative_tendon_stiffness.xml",
              "stiffness", "\"-5\"");
}

TEST(PluginConfigError, NonPositiveRadius) {
  Case c;
  c.contact = "geom1=floor geom2=ball surface2=sphere params2=-0.02 stiffness=1e4,0.1";
  const std::string message = ErrorOf("negative_radius.xml", c);
  ExpectNames(message, "negative_radius.xml", "params2", "\"-0.02\"");
  c.contact = "geom1=floor geom2=ball surface2=sphere params2=0 stiffness=1e4,0.1";
  ExpectNames(ErrorOf("zero_radius.xml", c), "zero_radius.xml", "params2", "\"0\"");
}

TEST(PluginConfigError, SingularRelativeCurvatureAtTheInitialContact) {
  // A cylinder lying on a plane: K1 + K~2 = diag(1/R, 0) is singular; a rolling (2-DoF) contact
  // cannot use it.
  const std::string xml = R"(<mujoco>
  <compiler angle="radian"/>
  <size nuserdata="42"/>
  <worldbody>
    <geom name="floor" type="plane" size="1 1 0.01"/>
    <body name="roller" pos="0 0 0.01" quat="0.7071067811865476 0.7071067811865476 0 0"><freejoint/>
      <geom name="roller" type="cylinder" size="0.01 0.02"/></body>
  </worldbody>
  <custom><text name="biomorph:contact:roll" data="geom1=floor geom2=roller stiffness=1e4,0.1"/></custom>
</mujoco>)";
  const std::string path = WriteModel("singular_curvature.xml", xml);
  std::string message;
  try {
    LoadModel(path);
  } catch (const ConfigError& e) {
    message = e.what();
  }
  ExpectNames(message, "singular_curvature.xml", "type", "\"rolling\"");
  EXPECT_NE(message.find("singular relative curvature"), std::string::npos) << message;
  EXPECT_NE(message.find("biomorph:contact:roll"), std::string::npos) << message;
  // The same pair as a hinge is fine.
  ModelPtr hinge = LoadModel(WriteModel(
      "singular_curvature_hinge.xml",
      Substitute(xml, "stiffness=1e4,0.1", "type=hinge stiffness=1e4,0.1")));
  EXPECT_NE(FindInstance(hinge.get()), nullptr);
}

TEST(PluginConfigError, TooLittleNuserdata) {
  Case c;
  c.nuserdata = "10";
  const std::string message = ErrorOf("small_userdata.xml", c);
  ExpectNames(message, "small_userdata.xml", "nuserdata", "\"10\"");
  EXPECT_NE(message.find("nuserdata >= " + std::to_string(layout::Required(1, 0))),
            std::string::npos)
      << message;
}

TEST(PluginConfigError, TendonWithoutSites) {
  Case c;
  c.tendons = R"(<text name="biomorph:tendon:fixed" data="stiffness=100"/>)";
  const std::string message = ErrorOf("fixed_tendon.xml", c);
  ExpectNames(message, "fixed_tendon.xml", "biomorph:tendon:fixed", "\"fixed\"");
  EXPECT_NE(message.find("sites"), std::string::npos) << message;
}

TEST(PluginConfigError, MotorThatProducesForce) {
  Case c;
  c.tendons = R"(<text name="biomorph:tendon:string" data="stiffness=100 motor=motor_force"/>)";
  ExpectNames(ErrorOf("motor_force.xml", c), "motor_force.xml", "motor", "\"motor_force\"");
  c.tendons = R"(<text name="biomorph:tendon:string" data="stiffness=100 motor=nosuchmotor"/>)";
  ExpectNames(ErrorOf("motor_unknown.xml", c), "motor_unknown.xml", "motor", "\"nosuchmotor\"");
}

TEST(PluginConfigError, UnknownKeyBadNumberAndBadEnums) {
  Case c;
  c.contact = std::string(kGoodContact) + " stifness=3";
  ExpectNames(ErrorOf("unknown_key.xml", c), "unknown_key.xml", "stifness", "\"3\"");
  c.contact = "geom1=floor geom2=ball stiffness=1e4,abc";
  ExpectNames(ErrorOf("bad_number.xml", c), "bad_number.xml", "stiffness", "\"1e4,abc\"");
  c.contact = "geom1=floor geom2=ball stiffness=1e4,nan";
  ExpectNames(ErrorOf("nan_number.xml", c), "nan_number.xml", "stiffness", "\"1e4,nan\"");
  c.contact = "geom1=floor geom2=ball stiffness=1e4";
  ExpectNames(ErrorOf("short_vector.xml", c), "short_vector.xml", "stiffness", "\"1e4\"");
  c.contact = "geom1=floor geom2=ball type=hinge hinge_axis=z stiffness=1e4,0.1";
  ExpectNames(ErrorOf("bad_axis.xml", c), "bad_axis.xml", "hinge_axis", "\"z\"");
  c.contact = "geom1=floor geom2=ball type=slider stiffness=1e4,0.1";
  ExpectNames(ErrorOf("bad_type.xml", c), "bad_type.xml", "type", "\"slider\"");
  c.contact = "geom1=floor geom2=ball hinge_axis=x stiffness=1e4,0.1";
  ExpectNames(ErrorOf("axis_rolling.xml", c), "axis_rolling.xml", "hinge_axis", "\"x\"");
  c.contact = "geom1=floor geom2=ball stiffness=1e4,0.1 unilateral=yes";
  ExpectNames(ErrorOf("bad_bool.xml", c), "bad_bool.xml", "unilateral", "\"yes\"");
  c.contact = "geom1=floor geom2=ball stiffness=1e4,0.1 passive_rolling=on";
  ExpectNames(ErrorOf("bad_passive.xml", c), "bad_passive.xml", "passive_rolling", "\"on\"");
  c.contact = "geom1=floor geom2=ball stiffness=1e4,0.1 stiffness=1,1";
  ExpectNames(ErrorOf("twice.xml", c), "twice.xml", "stiffness", "twice");
  c.contact = "geom1=floor geom2=ball stiffness=1e4,0.1 junk";
  ExpectNames(ErrorOf("not_pair.xml", c), "not_pair.xml", "junk", "key=value");
  c.contact = "geom1=floor geom2=ball stiffness=1e4,0.1 preload=1,2";
  ExpectNames(ErrorOf("short_preload.xml", c), "short_preload.xml", "preload", "\"1,2\"");
  c.contact = "geom1=floor geom2=ball stiffness=1e4,0.1 quat2=0,0,0,0";
  ExpectNames(ErrorOf("zero_quat.xml", c), "zero_quat.xml", "quat2", "\"0,0,0,0\"");
}

TEST(PluginConfigError, GeomsThatCannotMakeAContact) {
  Case c;
  c.contact = "geom1=floor geom2=rod stiffness=1e4,0.1";  // a capsule has no default surface
  ExpectNames(ErrorOf("capsule.xml", c), "capsule.xml", "geom2", "\"rod\"");
  c.contact = "geom1=floor geom2=floor stiffness=1e4,0.1";
  ExpectNames(ErrorOf("same_geom.xml", c), "same_geom.xml", "geom2", "\"floor\"");
  c.contact = "geom1=ball geom2=rod surface2=sphere params2=0.002 stiffness=1e4,0.1";
  ExpectNames(ErrorOf("same_body.xml", c), "same_body.xml", "geom2", "\"rod\"");
  c.contact = "geom1=floor geom2=post stiffness=1e4,0.1";  // both fixed to the world
  ExpectNames(ErrorOf("both_fixed.xml", c), "both_fixed.xml", "geom2", "\"post\"");
  c.contact = "geom1=floor geom2=ball surface2=saddle stiffness=1e4,0.1";
  ExpectNames(ErrorOf("saddle_no_params.xml", c), "saddle_no_params.xml", "params2", "missing");
}

TEST(PluginConfigError, BodiesNotInContact) {
  Case c;
  c.ball_z = "0.03";  // 10 mm above the floor
  const std::string message = ErrorOf("apart.xml", c);
  ExpectNames(message, "apart.xml", "tolerance", "\"0.0001\"");
  EXPECT_NE(message.find("0.01 m apart"), std::string::npos) << message;
  // Given coordinates far from the touching point are rejected too.
  Case given;
  given.contact = "geom1=floor geom2=ball alpha1=0.1,0 alpha2=0,0 stiffness=1e4,0.1";
  ExpectNames(ErrorOf("given_apart.xml", given), "given_apart.xml", "tolerance", "\"0.0001\"");
}

TEST(PluginConfigError, MisspeltPluginElement) {
  Case c;
  c.tendons = R"(<text name="biomorph:contacts:x" data="stiffness=1"/>)";
  ExpectNames(ErrorOf("misspelt_element.xml", c), "misspelt_element.xml", "biomorph:contacts:x",
              "not a plugin element");
  c.tendons = R"(<text name="biomorph:tendon" data="stiffness=1"/>)";
  ExpectNames(ErrorOf("nameless_tendon.xml", c), "nameless_tendon.xml", "biomorph:tendon",
              "not a plugin element");
  // Other parts' elements are left alone.
  c.tendons = R"(<text name="biomorph:controller" data="object=ball rate=100"/>)";
  EXPECT_EQ(ErrorOf("controller_element.xml", c), "");
}

TEST(PluginConfigError, MuJoCoLoadErrorIsWrapped) {
  const std::string path = WriteModel("broken.xml", "<mujoco><worldbody><geom type=\"nosuch\"/>");
  try {
    LoadModel(path);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("broken.xml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("MuJoCo"), std::string::npos) << e.what();
  }
  EXPECT_THROW(LoadModel(::testing::TempDir() + "/does_not_exist.xml"), ConfigError);
}

TEST(PluginConfigError, FailedAttachLeavesNothingInstalled) {
  mjcb_passive = nullptr;
  mjcb_contactfilter = nullptr;
  Case c;
  c.contact = "geom1=floor geom2=nosuchgeom stiffness=1e4,0.1";
  EXPECT_NE(ErrorOf("failed_attach.xml", c), "");
  EXPECT_EQ(mjcb_passive, nullptr);
  EXPECT_EQ(mjcb_contactfilter, nullptr);
}

}  // namespace
}  // namespace biomorph
