// --set ELEMENT.KEY=VALUE (plugin/mujoco/model_loader.h): the override parsed, applied to the
// parsed model before it compiles, and validated by the compiler as the file's own keys are.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/mujoco/mjcf_override.h"
#include "plugin/mujoco/model_loader.h"

namespace biomorph {
namespace {

std::string Scene(const std::string& name) { return std::string(BIOMORPH_MODEL_DIR) + "/" + name; }

int InstanceId(const mjModel* m, const std::string& name) { return mj_name2id(m, mjOBJ_PLUGIN, name.c_str()); }

std::string ControllerText(const mjModel* m) {
  const int id = mj_name2id(m, mjOBJ_TEXT, "biomorph:controller");
  return id < 0 ? "" : std::string(m->text_data + m->text_adr[id]);
}

struct ParseCase {
  const char* text;
  const char* element;
  const char* key;
  const char* value;
};

TEST(ConfigOverride, ParsesElementKeyAndValueAtTheLastDotBeforeTheEquals) {
  const ParseCase cases[] = {
      {"f1_tip.friction=0.8", "f1_tip", "friction", "0.8"},
      {"controller.kp=400", "controller", "kp", "400"},
      {"biomorph:controller.translation=0,0,0.005", "biomorph:controller", "translation", "0,0,0.005"},
      {"a.b.c=1.5", "a.b", "c", "1.5"},       // an element name with a dot
      {"x.y=a=b", "x", "y", "a=b"},           // the first '=' ends the key
  };
  for (const ParseCase& c : cases) {
    const ConfigOverride o = ParseConfigOverride(c.text);
    EXPECT_EQ(o.element, c.element) << c.text;
    EXPECT_EQ(o.key, c.key) << c.text;
    EXPECT_EQ(o.value, c.value) << c.text;
  }
}

struct EditCase {
  const char* what;
  const char* xml;
  ConfigOverride o;
  const char* expected;  // nullptr: not applicable (no such element)
};

TEST(ConfigOverride, EditsTheFilesTextAndNothingElse) {
  const EditCase cases[] = {
      {"a value replaced in place",
       R"(<plugin plugin="biomorph.contact"><instance name="a"><config key="k" value="1"/></instance></plugin>)",
       {"a", "k", "2"},
       R"(<plugin plugin="biomorph.contact"><instance name="a"><config key="k" value="2"/></instance></plugin>)"},
      {"single quotes, value before key, a tag across lines",
       "<plugin plugin='biomorph.tendon'>\n <instance name='t'>\n  <config value='5'\n   key='tmax' />\n </instance></plugin>",
       {"t", "tmax", "7"},
       "<plugin plugin='biomorph.tendon'>\n <instance name='t'>\n  <config value='7'\n   key='tmax' />\n </instance></plugin>"},
      {"a missing key added to its instance",
       R"(<plugin plugin="biomorph.contact"><instance name="a"><config key="k" value="1"/></instance></plugin>)",
       {"a", "friction", "0.5"},
       R"(<plugin plugin="biomorph.contact"><instance name="a"><config key="k" value="1"/><config key="friction" value="0.5"/></instance></plugin>)"},
      {"an empty instance opened",
       R"(<plugin plugin="biomorph.tendon"><instance name="t"/></plugin>)",
       {"t", "stiffness", "10"},
       R"(<plugin plugin="biomorph.tendon"><instance name="t"><config key="stiffness" value="10"/></instance></plugin>)"},
      {"a commented-out instance of the same name left alone",
       R"(<!-- <instance name="a"><config key="k" value="0"/></instance> --><plugin plugin="biomorph.contact"><instance name="a"><config key="k" value="1"/></instance></plugin>)",
       {"a", "k", "3"},
       R"(<!-- <instance name="a"><config key="k" value="0"/></instance> --><plugin plugin="biomorph.contact"><instance name="a"><config key="k" value="3"/></instance></plugin>)"},
      {"another plugin's instance is not biomorph's",
       R"(<plugin plugin="mujoco.elasticity.cable"><instance name="a"><config key="k" value="1"/></instance></plugin>)",
       {"a", "k", "3"}, nullptr},
      {"a text element's token replaced, the others kept",
       R"(<custom><text name="biomorph:controller" data="object=ball  kp=900 kv=60"/></custom>)",
       {"biomorph:controller", "kp", "400"},
       R"(<custom><text name="biomorph:controller" data="object=ball kp=400 kv=60"/></custom>)"},
      {"a text element's token appended, a value escaped",
       R"(<custom><text name="c" data="a=1"/></custom>)",
       {"c", "b", "x&y"},
       R"(<custom><text name="c" data="a=1 b=x&amp;y"/></custom>)"},
      {"an element the file does not have",
       R"(<plugin plugin="biomorph.contact"><instance name="a"/></plugin>)",
       {"b", "k", "1"}, nullptr},
  };
  for (const EditCase& c : cases) {
    std::string xml = c.xml;
    const bool applied = internal::ApplyOverride(xml, c.o);
    EXPECT_EQ(applied, c.expected != nullptr) << c.what;
    EXPECT_EQ(xml, c.expected ? c.expected : c.xml) << c.what;
  }
}

TEST(ConfigOverride, RefusesTextsThatAreNotElementKeyValue) {
  for (const char* text : {"friction=0.8", "f1_tip.friction", "f1_tip.=1", ".friction=1", "f1_tip.friction=",
                           "f1_tip.friction=1 2", "f1_tip.fric tion=1"}) {
    try {
      ParseConfigOverride(text);
      ADD_FAILURE() << text << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("--set ") + text), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("ELEMENT.KEY=VALUE"), std::string::npos) << e.what();
    }
  }
}

TEST(ConfigOverride, ReplacesAPluginInstancesKeyAndLeavesTheOthers) {
  const ModelPtr plain = LoadModel(Scene("sphere_plane.xml"));
  const int id = InstanceId(plain.get(), "ball_floor");
  ASSERT_GE(id, 0);
  const std::string stiffness = mj_getPluginConfig(plain.get(), id, "stiffness");
  const ModelPtr changed = LoadModel(Scene("sphere_plane.xml"), {{"ball_floor", "friction", "0.3"}});
  EXPECT_STREQ(mj_getPluginConfig(changed.get(), id, "friction"), "0.3");
  EXPECT_EQ(mj_getPluginConfig(changed.get(), id, "stiffness"), stiffness);
  // Later overrides win.
  const ModelPtr twice =
      LoadModel(Scene("sphere_plane.xml"), {{"ball_floor", "friction", "0.3"}, {"ball_floor", "friction", "0.7"}});
  EXPECT_STREQ(mj_getPluginConfig(twice.get(), id, "friction"), "0.7");
}

// A plugin key is set through MuJoCo's own writer and parser: the model that comes back, with a key
// set to the value it had, is the same model and steps the same (every array compared, then 200 steps).
TEST(ConfigOverride, SettingAKeyToItsOwnValueGivesTheSameModelAndMotion) {
  const ModelPtr plain = LoadModel(Scene("hand3.xml"));
  const int tip = InstanceId(plain.get(), "f1_tip");
  ASSERT_GE(tip, 0);
  const ModelPtr same = LoadModel(Scene("hand3.xml"), {{"f1_tip", "friction", mj_getPluginConfig(plain.get(), tip, "friction")}});
  const mjModel* a = plain.get();
  const mjModel* b = same.get();
  ASSERT_EQ(a->nq, b->nq);
  ASSERT_EQ(a->nbody, b->nbody);
  ASSERT_EQ(a->nplugin, b->nplugin);
  ASSERT_EQ(a->npluginattr, b->npluginattr);
  EXPECT_EQ(std::string(a->plugin_attr, a->npluginattr), std::string(b->plugin_attr, b->npluginattr));
  for (int i = 0; i < a->nq; ++i) EXPECT_EQ(a->qpos0[i], b->qpos0[i]) << i << " diff " << a->qpos0[i] - b->qpos0[i];
  for (int i = 0; i < a->nbody; ++i) EXPECT_EQ(a->body_mass[i], b->body_mass[i]) << i;
  for (int i = 0; i < 3 * a->nsite; ++i) EXPECT_EQ(a->site_pos[i], b->site_pos[i]) << i;
  DataPtr da = MakeData(a), db = MakeData(b);
  for (int k = 0; k < 200; ++k) {
    mj_step(a, da.get());
    mj_step(b, db.get());
  }
  for (int i = 0; i < a->nq; ++i) EXPECT_EQ(da->qpos[i], db->qpos[i]) << i;
}

TEST(ConfigOverride, ReplacesOrAddsATokenOfACustomTextElement) {
  const ModelPtr plain = LoadModel(Scene("hand3.xml"));
  const std::string before = ControllerText(plain.get());
  const size_t kp = before.find(" kp=");
  ASSERT_NE(kp, std::string::npos) << before;
  ASSERT_EQ(before.find("warm_start="), std::string::npos) << before;
  const ModelPtr changed = LoadModel(Scene("hand3.xml"), {{"biomorph:controller", "kp", "400"},
                                                          {"biomorph:controller", "warm_start", "false"}});
  // kp's token replaced in place, warm_start appended, every other token as it was.
  std::string expected = before;
  expected.replace(kp + 1, expected.find(' ', kp + 1) - kp - 1, "kp=400");
  expected += " warm_start=false";
  EXPECT_EQ(ControllerText(changed.get()), expected);
}

TEST(ConfigOverride, ABadValueIsTheCompilersErrorNamingInstanceKeyAndValue) {
  try {
    LoadModel(Scene("sphere_plane.xml"), {{"ball_floor", "stiffness", "-3,0.1"}});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("biomorph.contact \"ball_floor\": stiffness: \"-3,0.1\" must be non-negative"),
              std::string::npos) << e.what();
  }
}

TEST(ConfigOverride, AnUnknownKeyIsRefusedByTheCompiler) {
  try {
    LoadModel(Scene("sphere_plane.xml"), {{"ball_floor", "frction", "0.3"}});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("frction"), std::string::npos) << e.what();
  }
}

TEST(ConfigOverride, AnElementThatIsNotInTheModelIsNamedWithWhatExists) {
  try {
    LoadModel(Scene("sphere_plane.xml"), {{"ball_flor", "friction", "0.3"}});
    ADD_FAILURE() << "accepted";
  } catch (const ConfigError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("--set ball_flor.friction=0.3"), std::string::npos) << what;
    EXPECT_NE(what.find("ball_floor"), std::string::npos) << "lists the instances: " << what;
    EXPECT_NE(what.find("sphere_plane.xml"), std::string::npos) << what;
  }
}

}  // namespace
}  // namespace biomorph
