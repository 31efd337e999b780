#pragma once
// Which camera a render uses: one of the model's named cameras, or a free camera given by
// lookat / distance / azimuth / elevation (MuJoCo's mjCAMERA_FREE conventions).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include <mujoco/mujoco.h>

namespace biomorph {

struct CameraSpec {
  // Non-empty: the model's <camera name="..."> (fixed, tracking or targeting as the model says).
  std::string name;
  // Free camera (used when name is empty). Absent fields keep mjv_defaultFreeCamera's values,
  // which are derived from the model's <statistic> centre and extent and <visual><global azimuth elevation>.
  std::optional<std::array<double, 3>> lookat;  // point looked at, world frame (m)
  std::optional<double> distance;               // from lookat to the eye (m), > 0
  std::optional<double> azimuth;                // degrees, about world z
  std::optional<double> elevation;              // degrees, negative looks down

  bool HasFreeParameters() const { return lookat || distance || azimuth || elevation; }
};

// Names of the model's cameras in id order (unnamed cameras appear as "#<id>").
std::vector<std::string> CameraNames(const mjModel* m);

// The mjvCamera for spec. Throws std::invalid_argument naming the camera and listing the model's
// cameras when the name is unknown, or naming the field when a free-camera value is invalid or
// free-camera values are given together with a camera name.
mjvCamera MakeCamera(const mjModel* m, const CameraSpec& spec);

}  // namespace biomorph
