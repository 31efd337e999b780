// Fixed-size Eigen types used throughout biomorph's mathematics (no MuJoCo types here).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace biomorph {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Vec5 = Eigen::Matrix<double, 5, 1>;  // contact coordinates (alpha_f, alpha_o, psi)
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using RowVec2 = Eigen::RowVector2d;

inline constexpr double kPi = 3.141592653589793238462643383279502884;

// A rigid motion g in SE(3). Names follow Drake: X_AB is the pose of frame B in frame A
// (maps B-coordinates to A-coordinates).
using RigidTransform = Eigen::Isometry3d;

// True when every coefficient of every argument is finite: x * 0 is 0 for finite x and NaN for an
// infinity or a NaN, so the sum of those products is 0 exactly when all are finite (one pass, no
// early exits: cheaper than a chain of allFinite() for the few small matrices of a geometry).
template <typename... Matrices>
bool AllCoefficientsFinite(const Eigen::MatrixBase<Matrices>&... matrices) {
  double zero = 0.0;
  ((zero += (matrices.derived().array() * 0.0).sum()), ...);
  return zero == 0.0;
}

// Twist coordinates xi = (v, w) in the thesis's order (eq. 1.9): linear part first.
// A wrench is likewise (force, moment).

}  // namespace biomorph
