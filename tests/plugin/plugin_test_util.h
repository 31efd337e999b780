// Helpers shared by the plugin tests: model paths, MJCF text edits (a key on every contact, the
// scene without its plugins), and small computations done here independently of the adapter.
#pragma once

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>
#include <unistd.h>

#include "plugin/mujoco/model_loader.h"
#include "plugin/mujoco/mujoco_eigen.h"
#include "plugin/mujoco/plant.h"
#include "tests/plugin/mjcf_number.h"

namespace biomorph::test {

// A scene of the repository's models/.
inline std::string ModelPath(const std::string& file) { return std::string(BIOMORPH_MODEL_DIR) + "/" + file; }
// A test-only model of tests/plugin/models/.
inline std::string TestModelPath(const std::string& file) {
  return std::string(BIOMORPH_PLUGIN_TEST_MODEL_DIR) + "/" + file;
}

inline std::string ReadFile(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

// Writes xml to a file in the test's temporary directory; returns its path. The name carries the
// process id: ctest runs the cases of one executable as parallel processes sharing that directory,
// and a parameterized case must not load another's scene.
inline std::string WriteModel(const std::string& file, const std::string& xml) {
  const std::string path = ::testing::TempDir() + "/" + std::to_string(::getpid()) + "_" + file;
  std::ofstream out(path);
  out << xml;
  return path;
}

// Replaces every occurrence of `key` in `text` by `value`.
inline std::string Substitute(std::string text, const std::string& key, const std::string& value) {
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size())) {
    text.replace(at, key.size(), value);
  }
  return text;
}

// Adds <config key="key" value="value"/> to every instance of `plugin` in the MJCF text; sets
// *edited to the number of instances changed.
inline std::string WithConfigOnEveryInstance(std::string xml, const std::string& plugin, const std::string& key,
                                             const std::string& value, int* edited) {
  *edited = 0;
  const std::string open = "<plugin plugin=\"" + plugin + "\"";
  for (size_t at = xml.find(open); at != std::string::npos; at = xml.find(open, at + 1)) {
    const size_t end = xml.find("</plugin>", at);
    for (size_t instance = xml.find("<instance", at); instance != std::string::npos && instance < end;
         instance = xml.find("<instance", instance + 1)) {
      const size_t close = xml.find('>', instance);
      const std::string config = "<config key=\"" + key + "\" value=\"" + value + "\"/>";
      xml.insert(close + 1, config);
      ++*edited;
    }
  }
  return xml;
}

// The scene `file` (in models/) with <config key value/> added to every biomorph.contact instance,
// written to the test's temporary directory as `written`; returns its path.
inline std::string WithKeyOnEveryContact(const std::string& file, const std::string& key, const std::string& value,
                                         const std::string& written, int* edited) {
  return WriteModel(written, WithConfigOnEveryInstance(ReadFile(ModelPath(file)), "biomorph.contact", key, value, edited));
}

// The MJCF text without its comments.
inline std::string WithoutComments(std::string xml) {
  for (size_t at = xml.find("<!--"); at != std::string::npos; at = xml.find("<!--", at)) {
    xml.erase(at, xml.find("-->", at) + 3 - at);
  }
  return xml;
}

// Removes every element <tag ...>...</tag> (or <tag .../>) from the MJCF text (without comments).
inline std::string WithoutElements(std::string xml, const std::string& tag) {
  for (size_t at = xml.find("<" + tag); at != std::string::npos; at = xml.find("<" + tag, at)) {
    const size_t close = xml.find('>', at);
    size_t end;
    if (xml[close - 1] == '/') {
      end = close + 1;
    } else {
      end = xml.find("</" + tag + ">", close) + tag.size() + 3;
    }
    xml.erase(at, end - at);
  }
  return xml;
}

// The same scene for MuJoCo alone: without its <extension> (the plugin instances) and, when
// `drop_excludes`, without its <exclude> elements (so MuJoCo collides the pairs the plugin owned).
inline std::string PlainScene(const std::string& xml, bool drop_excludes) {
  std::string plain = WithoutElements(WithoutComments(xml), "extension");
  if (drop_excludes) plain = WithoutElements(plain, "exclude");
  EXPECT_EQ(plain.find("biomorph."), std::string::npos);
  return plain;
}

// Loads the scene at `path` as MuJoCo alone (PlainScene).
inline ModelPtr LoadPlain(const std::string& path, bool drop_excludes) {
  const std::string file = path.substr(path.find_last_of('/') + 1);
  return LoadModel(WriteModel("plain_" + std::string(drop_excludes ? "noexclude_" : "") + file,
                              PlainScene(ReadFile(path), drop_excludes)));
}

// Relative rotation vector of body b from orientation R0 (world frame).
inline Vec3 RotationFrom(const Mat3& R0, const mjData* d, int body) {
  const Mat3 R = ToMat3(d->xmat + 9 * body);
  const Eigen::AngleAxisd aa(R * R0.transpose());
  return aa.angle() * aa.axis();
}

// MuJoCo's own passive forces at d's state (joint springs and damping, ...), without the plugins':
// the same state evaluated on `plain`, the scene without its <extension>.
inline std::vector<double> MuJoCoPassive(const mjModel* plain, const mjModel* m, const mjData* d) {
  DataPtr p = MakeData(plain);
  mju_copy(p->qpos, d->qpos, m->nq);
  mju_copy(p->qvel, d->qvel, m->nv);
  mju_copy(p->ctrl, d->ctrl, m->nu);
  p->time = d->time;
  mj_forward(plain, p.get());
  return std::vector<double>(p->qfrc_passive, p->qfrc_passive + m->nv);
}

// Bitwise comparison of n numbers.
inline bool SameBits(const mjtNum* a, const mjtNum* b, int n) { return std::memcmp(a, b, sizeof(mjtNum) * n) == 0; }

}  // namespace biomorph::test
