#include "render/camera_spec.h"

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace biomorph {

std::vector<std::string> CameraNames(const mjModel* m) {
  std::vector<std::string> names;
  for (int i = 0; i < m->ncam; ++i) {
    const char* name = mj_id2name(m, mjOBJ_CAMERA, i);
    names.push_back(name != nullptr && name[0] != '\0' ? std::string(name) : "#" + std::to_string(i));
  }
  return names;
}

namespace {

void RequireFinite(const char* field, double value) {
  if (!std::isfinite(value)) {
    std::ostringstream os;
    os << "camera: free-camera " << field << " = " << value << " is not finite";
    throw std::invalid_argument(os.str());
  }
}

}  // namespace

mjvCamera MakeCamera(const mjModel* m, const CameraSpec& spec) {
  if (m == nullptr) throw std::invalid_argument("camera: the model is null");
  mjvCamera cam;
  mjv_defaultCamera(&cam);
  if (!spec.name.empty()) {
    if (spec.HasFreeParameters()) {
      throw std::invalid_argument("camera: '" + spec.name +
                                  "' is a model camera; lookat/distance/azimuth/elevation apply only to the "
                                  "free camera (leave the name empty)");
    }
    int id = mj_name2id(m, mjOBJ_CAMERA, spec.name.c_str());
    if (id < 0 && spec.name.size() > 1 && spec.name[0] == '#') {
      // "#<id>" selects an unnamed camera by index, as CameraNames() prints it.
      char* end = nullptr;
      const long parsed = std::strtol(spec.name.c_str() + 1, &end, 10);
      if (end != nullptr && *end == '\0' && parsed >= 0 && parsed < m->ncam) id = static_cast<int>(parsed);
    }
    if (id < 0) {
      std::string list;
      for (const std::string& n : CameraNames(m)) list += (list.empty() ? "" : ", ") + n;
      throw std::invalid_argument("camera: the model has no camera named '" + spec.name + "' (available: " +
                                  (list.empty() ? std::string("none; use the free camera") : list) + ")");
    }
    cam.type = mjCAMERA_FIXED;
    cam.fixedcamid = id;
    return cam;
  }
  mjv_defaultFreeCamera(m, &cam);
  if (spec.lookat) {
    for (int i = 0; i < 3; ++i) {
      RequireFinite("lookat", (*spec.lookat)[i]);
      cam.lookat[i] = (*spec.lookat)[i];
    }
  }
  if (spec.distance) {
    RequireFinite("distance", *spec.distance);
    if (*spec.distance <= 0) {
      std::ostringstream os;
      os << "camera: free-camera distance = " << *spec.distance << " must be > 0";
      throw std::invalid_argument(os.str());
    }
    cam.distance = *spec.distance;
  }
  if (spec.azimuth) {
    RequireFinite("azimuth", *spec.azimuth);
    cam.azimuth = *spec.azimuth;
  }
  if (spec.elevation) {
    RequireFinite("elevation", *spec.elevation);
    cam.elevation = *spec.elevation;
  }
  return cam;
}

}  // namespace biomorph
