// The plugin refuses to register when the MuJoCo library it runs against is not the version it was
// built for. This program links only MuJoCo; it loads a build of the plugin's sources that expects
// MuJoCo 0.0.1 (tests/plugin/CMakeLists.txt) and captures MuJoCo's warnings: the library warns,
// naming both versions, and registers nothing, so a model that uses the plugins does not load.
// The regular build, loaded next into the same process, does register.
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

namespace {

std::vector<std::string> g_warnings;

void CaptureWarning(const char* message) { g_warnings.emplace_back(message); }

std::string Version(int v) {
  return std::to_string(v / 1000000) + "." + std::to_string(v / 1000 % 1000) + "." + std::to_string(v % 1000);
}

TEST(PluginVersionRefusal, ALibraryBuiltForAnotherMuJoCoWarnsAndRegistersNothing) {
  int slot = -1;
  ASSERT_EQ(mjp_getPlugin("biomorph.contact", &slot), nullptr) << "this program must not link the plugin";
  mju_user_warning = &CaptureWarning;
  mj_loadPluginLibrary(BIOMORPH_OTHER_VERSION_LIBRARY);
  mju_user_warning = nullptr;

  ASSERT_EQ(g_warnings.size(), 1u);
  const std::string& warning = g_warnings[0];
  EXPECT_NE(warning.find("0.0.1"), std::string::npos) << warning;               // what it was built for
  EXPECT_NE(warning.find(Version(mj_version())), std::string::npos) << warning;  // what it runs against
  EXPECT_NE(warning.find("biomorph.contact"), std::string::npos) << warning;
  EXPECT_EQ(mjp_getPlugin("biomorph.contact", &slot), nullptr);
  EXPECT_EQ(mjp_getPlugin("biomorph.tendon", &slot), nullptr);

  // A model that uses the plugins is then MuJoCo's load error.
  char error[1000] = "";
  mjModel* m = mj_loadXML((std::string(BIOMORPH_MODEL_DIR) + "/sphere_plane.xml").c_str(), nullptr, error,
                          sizeof(error));
  EXPECT_EQ(m, nullptr);
  EXPECT_NE(std::string(error).find("biomorph.contact"), std::string::npos) << error;
  if (m) mj_deleteModel(m);

  // The library built for this MuJoCo registers, silently.
  g_warnings.clear();
  mju_user_warning = &CaptureWarning;
  mj_loadPluginLibrary(BIOMORPH_PLUGIN_LIBRARY);
  mju_user_warning = nullptr;
  EXPECT_TRUE(g_warnings.empty()) << g_warnings[0];
  EXPECT_NE(mjp_getPlugin("biomorph.contact", &slot), nullptr);
  EXPECT_NE(mjp_getPlugin("biomorph.tendon", &slot), nullptr);
}

}  // namespace
