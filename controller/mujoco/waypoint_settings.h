// The controller keys that give the object's reference as waypoints (README.md, "The controller's
// settings"): `waypoints`, the list in the element, or `pose_file`, a CSV file of poses.
//   waypoints=t,x,y,z,rx,ry,rz;t,x,y,z,rx,ry,rz;...   time (s), displacement from the start
//       position in world axes (m), rotation vector from the start orientation in its body axes (deg)
//   pose_file=PATH    one row t,x,y,z,qw,qx,qy,qz per waypoint: the same time and displacement, the
//       rotation from the start orientation as a unit quaternion (body axes); '#' starts a comment
//       line, a first row "t,x,y,z,qw,qx,qy,qz" is a header; a relative PATH is from the model's folder
// Both say the same thing (WaypointTrajectory, controller/trajectory/waypoint_trajectory.h).
#pragma once

#include <string>
#include <vector>

#include "controller/trajectory/waypoint_trajectory.h"
#include "plugin/mujoco/config_element.h"

namespace biomorph {

// The waypoints of `waypoints` or `pose_file` (empty if neither is given), validated. Throws
// ConfigError naming the model file, the element, the key, the waypoint (the file and line) and
// the value: a bad count or number, times not increasing, a first waypoint off the start pose, a
// file that cannot be read, both keys, or either with a key of the minimum-jerk move.
std::vector<Waypoint> ReadWaypoints(const ConfigElement& e, const std::string& model_path);

}  // namespace biomorph
