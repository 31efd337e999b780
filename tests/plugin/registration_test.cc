// Registration and instance lifecycle: linking libbiomorph_plugin registers biomorph.contact and
// biomorph.tendon once, with their configuration keys as declared attributes; every mjData owns one
// object per instance, made by mj_makeData (and mj_copyData into a new mjData), kept through
// mj_resetData and mj_copyData into an existing mjData, freed by mj_deleteData; the version check's
// message.
#include <cstring>
#include <iterator>
#include <set>
#include <string>

#include <gtest/gtest.h>

#include "plugin/mujoco/config.h"
#include "plugin/mujoco/contact_plugin.h"
#include "plugin/mujoco/register.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

using test::ModelPath;

const mjpPlugin* Registered(const char* name, int* slot) { return mjp_getPlugin(name, slot); }

TEST(PluginRegistration, BothPluginsAreRegisteredOnceWhenTheLibraryIsLinked) {
  EXPECT_TRUE(PluginsRegistered());
  int contact_slot = -1, tendon_slot = -1;
  ASSERT_NE(Registered("biomorph.contact", &contact_slot), nullptr);
  ASSERT_NE(Registered("biomorph.tendon", &tendon_slot), nullptr);
  EXPECT_NE(contact_slot, tendon_slot);
  int biomorph_slots = 0;
  for (int slot = 0; slot < mjp_pluginCount(); ++slot) {
    const mjpPlugin* p = mjp_getPluginAtSlot(slot);
    if (p && std::strncmp(p->name, "biomorph.", 9) == 0) ++biomorph_slots;
  }
  EXPECT_EQ(biomorph_slots, 2);
}

template <size_t N>
std::set<std::string> KeySet(const char* const (&keys)[N]) {
  return std::set<std::string>(std::begin(keys), std::end(keys));
}

std::set<std::string> Attributes(const mjpPlugin* p) {
  std::set<std::string> out;
  for (int i = 0; i < p->nattribute; ++i) out.insert(p->attributes[i]);
  return out;
}

TEST(PluginRegistration, TheDeclaredAttributesAreTheConfigurationKeys) {
  int slot = -1;
  const mjpPlugin* contact = Registered("biomorph.contact", &slot);
  const mjpPlugin* tendon = Registered("biomorph.tendon", &slot);
  ASSERT_NE(contact, nullptr);
  ASSERT_NE(tendon, nullptr);
  EXPECT_EQ(Attributes(contact), KeySet(kContactKeys));
  EXPECT_EQ(contact->nattribute, static_cast<int>(std::size(kContactKeys)));
  EXPECT_EQ(Attributes(tendon), KeySet(kTendonKeys));
  EXPECT_EQ(tendon->nattribute, static_cast<int>(std::size(kTendonKeys)));
  // The keys of plugin/README.md's schema tables.
  for (const char* key : {"geom1", "geom2", "surface1", "surface2", "params1", "params2", "pos1", "quat1", "pos2",
                          "quat2", "type", "hinge_axis", "stiffness", "damping", "preload", "friction", "fmin", "fmax",
                          "alpha1", "alpha2", "psi", "tolerance", "unilateral", "slip", "passive_rolling",
                          "integration"}) {
    EXPECT_TRUE(Attributes(contact).count(key)) << key;
  }
  for (const char* key : {"stiffness", "rest_length", "preload", "damping", "motor", "tmin", "tmax", "integration"}) {
    EXPECT_TRUE(Attributes(tendon).count(key)) << key;
  }
  // Passive forces only; the callbacks MuJoCo requires are there, and the contact draws.
  for (const mjpPlugin* p : {contact, tendon}) {
    EXPECT_EQ(p->capabilityflags, mjPLUGIN_PASSIVE) << p->name;
    EXPECT_NE(p->nstate, nullptr) << p->name;
    EXPECT_NE(p->init, nullptr) << p->name;
    EXPECT_NE(p->destroy, nullptr) << p->name;
    EXPECT_NE(p->reset, nullptr) << p->name;
    EXPECT_NE(p->advance, nullptr) << p->name;  // the springs' implicit step (plugin/README.md, "Integration")
    EXPECT_NE(p->copy, nullptr) << p->name;
    EXPECT_NE(p->compute, nullptr) << p->name;
  }
  EXPECT_NE(contact->visualize, nullptr);
}

TEST(PluginRegistration, TheVersionCheckNamesBothVersions) {
  EXPECT_EQ(internal::VersionMismatch(4001000, 4001000), "");
  const std::string message = internal::VersionMismatch(4002003, 4001000);
  EXPECT_NE(message.find("4.2.3"), std::string::npos) << message;
  EXPECT_NE(message.find("4.1.0"), std::string::npos) << message;
  EXPECT_NE(message.find("not registering"), std::string::npos) << message;
  const std::string old = internal::VersionMismatch(3012000, 4001000);
  EXPECT_NE(old.find("3.12.0"), std::string::npos) << old;
  // This build: the headers and the library it runs against agree, so it registered.
  EXPECT_EQ(BuiltMujocoVersion(), mjVERSION_HEADER);
  EXPECT_EQ(BuiltMujocoVersion(), mj_version());
  EXPECT_EQ(BuiltMujocoVersionString().rfind(std::to_string(mj_version() / 1000000) + ".", 0), 0u);
  EXPECT_NE(std::string(mj_versionString()).find(BuiltMujocoVersionString()), std::string::npos)
      << mj_versionString() << " vs " << BuiltMujocoVersionString();
}

// ---- instance lifecycle ------------------------------------------------------------------------

TEST(PluginLifecycle, EveryMjDataOwnsOneObjectPerInstance) {
  const int before = internal::LiveInstances();
  ModelPtr model = LoadModel(ModelPath("rolling_hinge.xml"));
  const mjModel* m = model.get();
  EXPECT_EQ(internal::LiveInstances(), before) << "the compiler's test mjData was freed with its instances";
  ASSERT_EQ(m->nplugin, 3);  // mcp, flexor, extensor
  const Plant plant(m);
  ASSERT_EQ(plant.num_contacts(), 1);
  ASSERT_EQ(plant.num_tendons(), 2);

  mjData* a = mj_makeData(m);
  EXPECT_EQ(internal::LiveInstances(), before + 3);
  for (int i = 0; i < m->nplugin; ++i) EXPECT_NE(a->plugin_data[i], 0u) << i;
  mjData* b = mj_copyData(nullptr, m, a);
  EXPECT_EQ(internal::LiveInstances(), before + 6);
  for (int i = 0; i < m->nplugin; ++i) EXPECT_NE(a->plugin_data[i], b->plugin_data[i]) << "shared instance " << i;

  // Step a: its outputs change; b's do not (each mjData has its own).
  for (int i = 0; i < 100; ++i) mj_step(m, a);
  EXPECT_GT(plant.contact(a, 0).force()(2), 0.0);
  EXPECT_EQ(plant.contact(b, 0).force().norm(), 0.0);

  // mj_copyData into an existing mjData keeps its objects and copies the state and the outputs.
  const uintptr_t b_contact = b->plugin_data[plant.contact_instance(0)];
  mj_copyData(b, m, a);
  EXPECT_EQ(b->plugin_data[plant.contact_instance(0)], b_contact);
  EXPECT_EQ(internal::LiveInstances(), before + 6);
  EXPECT_TRUE(test::SameBits(b->plugin_state, a->plugin_state, m->npluginstate));
  EXPECT_TRUE(test::SameBits(plant.contact(b, 0).force().data(), plant.contact(a, 0).force().data(), 6));
  EXPECT_EQ(plant.tendon(b, 1).tension(), plant.tendon(a, 1).tension());
  EXPECT_GT(plant.tendon(b, 1).tension(), 0.0);

  // mj_resetData keeps the objects, clears the outputs and resets the state (unseated at eta0).
  mj_resetData(m, a);
  EXPECT_EQ(internal::LiveInstances(), before + 6);
  const ContactView c = plant.contact(a, 0);
  EXPECT_EQ(c.force().norm(), 0.0);
  EXPECT_EQ(plant.tendon(a, 0).tension(), 0.0);
  EXPECT_EQ(c.state[contact_state::kSeated], 0.0);
  EXPECT_EQ(c.coordinates().alpha_f, c.constants->eta0.alpha_f);
  EXPECT_EQ(c.coordinates().alpha_o, c.constants->eta0.alpha_o);
  EXPECT_EQ(c.coordinates().psi, c.constants->eta0.psi);

  mj_deleteData(a);
  EXPECT_EQ(internal::LiveInstances(), before + 3);
  mj_deleteData(b);
  EXPECT_EQ(internal::LiveInstances(), before);
}

// A load that fails in the first instance, or in a later one after the earlier ones were built
// (rolling_hinge.xml: the contact, then the two tendons), leaves nothing behind.
TEST(PluginLifecycle, AFailedLoadLeavesNoInstanceAlive) {
  const int before = internal::LiveInstances();
  const std::string sphere = test::Substitute(test::ReadFile(ModelPath("sphere_plane.xml")), "value=\"1e4,0.1\"",
                                              "value=\"-1e4,0.1\"");
  const std::string hinge = test::Substitute(test::ReadFile(ModelPath("rolling_hinge.xml")),
                                             "<config key=\"stiffness\" value=\"1000\"/>",
                                             "<config key=\"stiffness\" value=\"-1000\"/>");
  for (const auto& [file, xml] : {std::make_pair("failing_sphere.xml", sphere), std::make_pair("failing_hinge.xml", hinge)}) {
    char error[2000] = "";
    mjModel* m = mj_loadXML(test::WriteModel(file, xml).c_str(), nullptr, error, sizeof(error));
    EXPECT_EQ(m, nullptr) << file;
    EXPECT_NE(std::string(error).find("stiffness"), std::string::npos) << error;
    EXPECT_EQ(internal::LiveInstances(), before) << file;
  }
}

TEST(PluginLifecycle, AModelWithoutBiomorphInstancesHasAnEmptyPlant) {
  ModelPtr plain = test::LoadPlain(ModelPath("sphere_plane.xml"), false);
  const Plant plant(plain.get());
  EXPECT_EQ(plant.num_contacts(), 0);
  EXPECT_EQ(plant.num_tendons(), 0);
  EXPECT_EQ(plant.ContactIndex("ball_floor"), -1);
  DataPtr d = MakeData(plain.get());
  mj_step(plain.get(), d.get());
  EXPECT_EQ(plant.PotentialEnergy(d.get()), 0.0);
}

}  // namespace
}  // namespace biomorph
