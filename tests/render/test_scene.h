#pragma once
// Helpers shared by the render tests: the test scene, a temporary directory, pixel predicates and
// an independent pinhole projection of world points into the image of a model camera.

#include <dirent.h>
#include <stdlib.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace biomorph::test {

inline std::string ScenePath() { return std::string(BIOMORPH_RENDER_TEST_DIR) + "/scene.xml"; }

// Loaded model + data after mj_forward, freed on destruction.
struct Scene {
  mjModel* m = nullptr;
  mjData* d = nullptr;
  Scene() {
    char err[1000] = "";
    m = mj_loadXML(ScenePath().c_str(), nullptr, err, sizeof err);
    if (m == nullptr) throw std::runtime_error("cannot load " + ScenePath() + ": " + err);
    d = mj_makeData(m);
    mj_forward(m, d);
  }
  ~Scene() {
    mj_deleteData(d);
    mj_deleteModel(m);
  }
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;
  int Id(int type, const char* name) const {
    const int id = mj_name2id(m, type, name);
    if (id < 0) throw std::runtime_error(std::string("test scene lacks ") + name);
    return id;
  }
};

// A fresh directory under $TMPDIR (or /tmp), removed with its files on destruction.
struct TempDir {
  std::string path;
  TempDir() {
    const char* t = std::getenv("TMPDIR");
    std::string pattern = std::string(t != nullptr && t[0] ? t : "/tmp") + "/biomorph-render-test-XXXXXX";
    std::vector<char> buf(pattern.begin(), pattern.end());
    buf.push_back('\0');
    if (mkdtemp(buf.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path = buf.data();
  }
  ~TempDir() {
    for (const std::string& f : Files()) ::unlink((path + "/" + f).c_str());
    ::rmdir(path.c_str());
  }
  // Names of all entries (hidden ones included), sorted.
  std::vector<std::string> Files() const {
    std::vector<std::string> out;
    if (DIR* dir = ::opendir(path.c_str())) {
      while (dirent* e = ::readdir(dir)) {
        const std::string n = e->d_name;
        if (n != "." && n != "..") out.push_back(n);
      }
      ::closedir(dir);
    }
    std::sort(out.begin(), out.end());
    return out;
  }
};

struct Pixel {
  int r, g, b;
};

inline Pixel At(const std::vector<uint8_t>& rgb, int width, int row, int col) {
  const size_t i = (static_cast<size_t>(row) * width + col) * 3;
  return {rgb[i], rgb[i + 1], rgb[i + 2]};
}

inline bool RedDominant(Pixel p) { return p.r > 60 && p.r > 2 * p.g && p.r > 2 * p.b; }
inline bool GreenDominant(Pixel p) { return p.g > 60 && p.g > 2 * p.r && p.g > 2 * p.b; }
inline bool BlueDominant(Pixel p) { return p.b > 60 && p.b > 2 * p.r && p.b > 1.5 * p.g; }

// Image coordinates (column, row from the top, in pixels) of world point p in a width x height
// image of a pinhole camera at `eye` looking along `forward`, image right `right` and up `up`
// (unit vectors), vertical field of view fovy (degrees), aspect ratio from the image size.
inline std::array<double, 2> ProjectPinhole(const double eye[3], const double right[3], const double up[3],
                                            const double forward[3], double fovy, const double p[3], int width,
                                            int height) {
  double x = 0, y = 0, z = 0;
  for (int i = 0; i < 3; ++i) {
    x += right[i] * (p[i] - eye[i]);
    y += up[i] * (p[i] - eye[i]);
    z += forward[i] * (p[i] - eye[i]);
  }
  const double t = std::tan(fovy * M_PI / 360.0);
  const double aspect = static_cast<double>(width) / height;
  const double x_ndc = x / z / (t * aspect);
  const double y_ndc = y / z / t;
  return {(x_ndc + 1) * 0.5 * width, (1 - y_ndc) * 0.5 * height};
}

// ... seen by model camera cam, with MuJoCo's conventions: the camera looks along its -z, image up
// is its +y, fovy is the model's cam_fovy.
inline std::array<double, 2> Project(const mjModel* m, const mjData* d, int cam, const double p[3], int width,
                                     int height) {
  const double* c = d->cam_xpos + 3 * cam;
  const double* R = d->cam_xmat + 9 * cam;  // columns: camera axes in world
  const double right[3] = {R[0], R[3], R[6]}, up[3] = {R[1], R[4], R[7]}, forward[3] = {-R[2], -R[5], -R[8]};
  return ProjectPinhole(c, right, up, forward, m->cam_fovy[cam], p, width, height);
}

// ... seen by a free camera (MuJoCo's conventions: forward (cos e cos a, cos e sin a, sin e) for
// azimuth a and elevation e, right (sin a, -cos a, 0), the eye `distance` behind `lookat`, the
// model's <visual><global fovy>).
inline std::array<double, 2> ProjectFree(const mjModel* m, const double lookat[3], double distance, double azimuth,
                                         double elevation, const double p[3], int width, int height) {
  const double a = azimuth * M_PI / 180.0, e = elevation * M_PI / 180.0;
  const double forward[3] = {std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e)};
  const double right[3] = {std::sin(a), -std::cos(a), 0};
  const double up[3] = {-std::sin(e) * std::cos(a), -std::sin(e) * std::sin(a), std::cos(e)};
  const double eye[3] = {lookat[0] - distance * forward[0], lookat[1] - distance * forward[1],
                         lookat[2] - distance * forward[2]};
  return ProjectPinhole(eye, right, up, forward, m->vis.global.fovy, p, width, height);
}

}  // namespace biomorph::test
