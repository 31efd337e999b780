// models/hand3.xml with the plugin attached (plugin/mujoco): its reader accepts the configuration,
// and the initial pose alone (without the configured alpha1, alpha2, psi) gives the plugin the
// same contact coordinates the generator computed.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "plugin/mujoco/plugin.h"
#include "plugin/mujoco/query.h"

namespace biomorph {
namespace {

std::string ModelPath() { return std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml"; }

// A copy of hand3.xml without the initial contact coordinates (the file needs no other file).
std::string WriteModelWithoutCoordinates() {
  std::ifstream in(ModelPath());
  std::stringstream text;
  text << in.rdbuf();
  const std::string stripped =
      std::regex_replace(text.str(), std::regex(R"( (alpha1|alpha2|psi)=[^ "]+)"), "");
  EXPECT_EQ(stripped.find("psi="), std::string::npos);
  const std::string path = ::testing::TempDir() + "hand3_without_coordinates.xml";
  std::ofstream out(path);
  out << stripped;
  return path;
}

TEST(Hand3PluginTest, ThePluginReadsTheHand) {
  ModelPtr model = LoadModel(ModelPath());
  const PluginInstance* instance = FindInstance(model.get());
  ASSERT_NE(instance, nullptr);
  EXPECT_EQ(instance->contacts.size(), 12u);
  EXPECT_EQ(instance->tendons.size(), 24u);
  for (const char* name : {"f1_mcp", "f2_pip", "f3_dip", "f1_tip"}) EXPECT_GE(instance->ContactIndex(name), 0);
  for (const char* name : {"f1_mcp_palmar", "f2_pip_extensor", "f3_dip_flexor"}) {
    EXPECT_GE(instance->TendonIndex(name), 0);
  }
}

TEST(Hand3PluginTest, ThePoseAloneGivesTheConfiguredCoordinates) {
  ModelPtr configured = LoadModel(ModelPath());
  ModelPtr from_pose = LoadModel(WriteModelWithoutCoordinates());
  mjData* d1 = mj_makeData(configured.get());
  mjData* d2 = mj_makeData(from_pose.get());
  mj_forward(configured.get(), d1);
  mj_forward(from_pose.get(), d2);
  const PluginInstance& p1 = *FindInstance(configured.get());
  const PluginInstance& p2 = *FindInstance(from_pose.get());
  ASSERT_EQ(p1.contacts.size(), p2.contacts.size());
  for (size_t i = 0; i < p1.contacts.size(); ++i) {
    const ContactView a = GetContact(p1, d1, static_cast<int>(i));
    const ContactView b = GetContact(p2, d2, static_cast<int>(i));
    ASSERT_EQ(a.name(), b.name());
    // The same contact point and normal.
    EXPECT_LT((a.origin() - b.origin()).norm(), 1e-9) << a.name();
    EXPECT_LT((a.rotation().col(2) - b.rotation().col(2)).norm(), 1e-9) << a.name();
    // The same coordinates, where the charts are the same: without coordinates the plugin turns
    // a sphere's chart (no quat given) so that the contact lies on its equator.
    const bool sphere = a.constants->config.side[0].kind == "sphere";
    for (int k = 0; k < 5 && !sphere; ++k) {
      // u coordinates (0, 2) and psi (4) are angles: compare modulo 2 pi.
      const bool angle = k == 0 || k == 2 || k == 4;
      const double diff = angle ? std::remainder(a.eta()(k) - b.eta()(k), 2 * M_PI) : a.eta()(k) - b.eta()(k);
      EXPECT_NEAR(diff, 0.0, 1e-8) << a.name() << " eta[" << k << "]";
    }
    // At the initial pose no spring is deflected.
    EXPECT_LT(a.deflection().norm(), 1e-9) << a.name();
    EXPECT_LT(b.deflection().norm(), 1e-9) << b.name();
  }
  mj_deleteData(d1);
  mj_deleteData(d2);
}

}  // namespace
}  // namespace biomorph
