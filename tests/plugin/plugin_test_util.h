// Helpers shared by the plugin tests.
#pragma once

#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include "plugin/mujoco/mujoco_eigen.h"
#include "plugin/mujoco/plugin.h"
#include "plugin/mujoco/query.h"

namespace biomorph::test {

inline std::string ModelPath(const std::string& file) {
  return std::string(BIOMORPH_MODEL_DIR) + "/" + file;
}

struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
using DataPtr = std::unique_ptr<mjData, DataDeleter>;

struct PlainModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
using PlainModelPtr = std::unique_ptr<mjModel, PlainModelDeleter>;

inline DataPtr MakeData(const mjModel* m) { return DataPtr(mj_makeData(m)); }

// Loads a model WITHOUT attaching the plugin (MuJoCo alone).
inline PlainModelPtr LoadPlain(const std::string& path) {
  char error[1000] = "";
  mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof(error));
  EXPECT_NE(m, nullptr) << error;
  return PlainModelPtr(m);
}

// Writes xml to a file in the test's temporary directory; returns its path.
inline std::string WriteModel(const std::string& file, const std::string& xml) {
  const std::string path = ::testing::TempDir() + "/" + file;
  std::ofstream out(path);
  out << xml;
  return path;
}

// The scene `file` (in models/) with `key_value` (e.g. "passive_rolling=true") added to every
// biomorph:contact element, written to the test's temporary directory as `written`; returns its
// path and sets *edited to the number of contacts changed.
inline std::string WithKeyOnEveryContact(const std::string& file, const std::string& key_value,
                                         const std::string& written, int* edited) {
  std::ifstream in(ModelPath(file));
  std::stringstream text;
  text << in.rdbuf();
  std::string xml = text.str();
  *edited = 0;
  for (size_t at = xml.find("biomorph:contact:"); at != std::string::npos; at = xml.find("biomorph:contact:", at + 1)) {
    const size_t data = xml.find("data=\"", at);
    if (data == std::string::npos) break;
    xml.insert(data + 6, key_value + " ");
    ++*edited;
  }
  return WriteModel(written, xml);
}

// Replaces every occurrence of `key` in `text` by `value`.
inline std::string Substitute(std::string text, const std::string& key, const std::string& value) {
  for (size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + value.size())) {
    text.replace(at, key.size(), value);
  }
  return text;
}

// Relative rotation vector of body b from orientation R0 (world frame).
inline Vec3 RotationFrom(const Mat3& R0, const mjData* d, int body) {
  const Mat3 R = ToMat3(d->xmat + 9 * body);
  const Eigen::AngleAxisd aa(R * R0.transpose());
  return aa.angle() * aa.axis();
}

// Generalized force of a tendon tension t computed from MuJoCo's ten_J (dense or sparse):
// out += scale * ten_J(row)
inline void AddTendonRow(const mjModel* m, const mjData* d, int tendon, double scale,
                         std::vector<double>* out) {
  if (mj_isSparse(m)) {
    const int adr = d->ten_J_rowadr[tendon];
    for (int k = 0; k < d->ten_J_rownnz[tendon]; ++k) {
      (*out)[d->ten_J_colind[adr + k]] += scale * d->ten_J[adr + k];
    }
  } else {
    for (int j = 0; j < m->nv; ++j) (*out)[j] += scale * d->ten_J[tendon * m->nv + j];
  }
}

}  // namespace biomorph::test
