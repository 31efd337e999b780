// Small conversions between MuJoCo's arrays and biomorph's Eigen types (adapter-internal).
#pragma once

#include <mujoco/mujoco.h>

#include "plugin/geometry/types.h"

namespace biomorph {

using RowMajorMat3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;

inline Vec3 ToVec3(const mjtNum* x) { return Vec3(x[0], x[1], x[2]); }

// MuJoCo stores 3x3 rotations row-major (xmat, geom_xmat).
inline Mat3 ToMat3(const mjtNum* xmat) { return Eigen::Map<const RowMajorMat3>(xmat); }

inline RigidTransform ToPose(const mjtNum* pos, const mjtNum* xmat) {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = ToMat3(xmat);
  X.translation() = ToVec3(pos);
  return X;
}

inline RigidTransform GeomPose(const mjData* d, int geom) {
  return ToPose(d->geom_xpos + 3 * geom, d->geom_xmat + 9 * geom);
}

// A body's velocity field from MuJoCo's com-based velocity d->cvel = [w; v at the subtree com
// of the body's root], both in world coordinates (valid after mj_comVel, i.e. in a passive-force
// plugin's compute).
struct BodyMotion {
  Vec3 w = Vec3::Zero();
  Vec3 v_reference = Vec3::Zero();
  Vec3 reference = Vec3::Zero();
  // Velocity of the body's material point at world position p.
  Vec3 VelocityAt(const Vec3& p) const { return v_reference + w.cross(p - reference); }
};

inline BodyMotion MotionOf(const mjModel* m, const mjData* d, int body) {
  BodyMotion motion;
  const mjtNum* cvel = d->cvel + 6 * body;
  motion.w = ToVec3(cvel);
  motion.v_reference = ToVec3(cvel + 3);
  motion.reference = ToVec3(d->subtree_com + 3 * m->body_rootid[body]);
  return motion;
}

}  // namespace biomorph
