// models/hand3.xml with the plugins: the plant has the hand's contacts and tendons, and the initial
// pose alone (without the configured alpha1, alpha2, psi) gives the plugin the same contact
// coordinates the generator computed.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/plant.h"

namespace biomorph {
namespace {

std::string ModelPath() { return std::string(BIOMORPH_MODEL_DIR) + "/hand3.xml"; }

// A copy of hand3.xml without the initial contact coordinates (the file needs no other file).
std::string WriteModelWithoutCoordinates() {
  std::ifstream in(ModelPath());
  std::stringstream text;
  text << in.rdbuf();
  const std::string stripped =
      std::regex_replace(text.str(), std::regex(R"re(<config key="(alpha1|alpha2|psi)" value="[^"]*"/>)re"), "");
  EXPECT_EQ(stripped.find("\"psi\""), std::string::npos);
  EXPECT_NE(text.str().find("\"psi\""), std::string::npos);
  const std::string path = ::testing::TempDir() + "hand3_without_coordinates.xml";
  std::ofstream out(path);
  out << stripped;
  return path;
}

TEST(Hand3PluginTest, ThePlantHasTheHandsContactsAndTendons) {
  ModelPtr model = LoadModel(ModelPath());
  const Plant plant(model.get());
  EXPECT_EQ(plant.num_contacts(), 12);
  EXPECT_EQ(plant.num_tendons(), 24);
  for (const char* name : {"f1_mcp", "f2_pip", "f3_dip", "f1_tip"}) EXPECT_GE(plant.ContactIndex(name), 0) << name;
  for (const char* name : {"f1_mcp_palmar", "f2_pip_extensor", "f3_dip_flexor"}) {
    EXPECT_GE(plant.TendonIndex(name), 0) << name;
  }
}

TEST(Hand3PluginTest, ThePoseAloneGivesTheConfiguredCoordinates) {
  ModelPtr configured = LoadModel(ModelPath());
  ModelPtr from_pose = LoadModel(WriteModelWithoutCoordinates());
  DataPtr d1 = MakeData(configured.get());
  DataPtr d2 = MakeData(from_pose.get());
  mj_forward(configured.get(), d1.get());
  mj_forward(from_pose.get(), d2.get());
  const Plant p1(configured.get()), p2(from_pose.get());
  ASSERT_EQ(p1.num_contacts(), p2.num_contacts());
  for (int i = 0; i < p1.num_contacts(); ++i) {
    const ContactView a = p1.contact(d1.get(), i);
    const ContactView b = p2.contact(d2.get(), i);
    ASSERT_EQ(a.name(), b.name());
    EXPECT_FALSE(b.constants->config.has_psi);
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
}

}  // namespace
}  // namespace biomorph
