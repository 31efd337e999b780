// Shared helpers for the dynamics tests: random states away from the Euler XYZ singularity and an
// independent (non-POE) kinetic and potential energy of a free body.
#pragma once

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "controller/dynamics/spatial_inertia.h"
#include "plugin/geometry/types.h"

namespace biomorph::testing {

inline Mat3 Rxyz(double alpha, double beta, double gamma) {
  return (Eigen::AngleAxisd(alpha, Vec3::UnitX()) * Eigen::AngleAxisd(beta, Vec3::UnitY()) *
          Eigen::AngleAxisd(gamma, Vec3::UnitZ()))
      .toRotationMatrix();
}

inline Mat3 RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}

inline RigidTransform RandomPose(std::mt19937& rng, double spread = 0.5) {
  std::uniform_real_distribution<double> u(-spread, spread);
  RigidTransform X = RigidTransform::Identity();
  X.linear() = RandomRotation(rng);
  X.translation() = Vec3(u(rng), u(rng), u(rng));
  return X;
}

// theta = [x y z alpha beta gamma] with |beta| <= 1.2 (cos beta >= 0.36): away from the
// gimbal lock at beta = +-pi/2.
inline Vec6 RandomTheta(std::mt19937& rng) {
  std::uniform_real_distribution<double> pos(-1.0, 1.0), ang(-M_PI, M_PI), beta(-1.2, 1.2);
  Vec6 theta;
  theta << pos(rng), pos(rng), pos(rng), ang(rng), beta(rng), ang(rng);
  return theta;
}

inline Vec6 RandomVector6(std::mt19937& rng, double scale = 1.0) {
  std::normal_distribution<double> normal(0.0, scale);
  Vec6 v;
  for (int i = 0; i < 6; ++i) v[i] = normal(rng);
  return v;
}

inline RigidBodyInertia RandomInertia(std::mt19937& rng) {
  std::uniform_real_distribution<double> mass(0.2, 2.0), off(-0.1, 0.1), moment(0.01, 0.05);
  RigidBodyInertia inertia;
  inertia.mass = mass(rng);
  inertia.com_B = Vec3(off(rng), off(rng), off(rng));
  inertia.R_BI = RandomRotation(rng);
  // Principal moments satisfying the triangle inequality (a physical body, as MuJoCo requires).
  const double a = moment(rng), b = moment(rng);
  inertia.principal_moments = Vec3(a, b, 0.5 * (a + b) + 0.4 * std::abs(a - b));
  return inertia;
}

// Pose g_PB(theta) = X_PB0 Trans(x, y, z) Rx Ry Rz written without the POE code.
inline RigidTransform DirectPose(const RigidTransform& X_PB0, const Vec6& theta) {
  RigidTransform rel = RigidTransform::Identity();
  rel.translation() = theta.head<3>();
  rel.linear() = Rxyz(theta[3], theta[4], theta[5]);
  return X_PB0 * rel;
}

// Kinetic energy from the body's velocities, without the POE code: the world angular velocity of
// Rx(a) Ry(b) Rz(g) is R0 (e_x a' + Rx e_y b' + Rx Ry e_z g'), the body origin moves with R0 p',
// the centre of mass with that plus w x (R c).
inline double DirectKineticEnergy(const RigidTransform& X_PB0, const RigidBodyInertia& inertia,
                                  const Vec6& theta, const Vec6& theta_dot) {
  const Mat3& R0 = X_PB0.linear();
  const Mat3 Rx = Eigen::AngleAxisd(theta[3], Vec3::UnitX()).toRotationMatrix();
  const Mat3 Ry = Eigen::AngleAxisd(theta[4], Vec3::UnitY()).toRotationMatrix();
  const Vec3 w = R0 * (Vec3::UnitX() * theta_dot[3] + Rx * Vec3::UnitY() * theta_dot[4] +
                       Rx * Ry * Vec3::UnitZ() * theta_dot[5]);
  const Mat3 R = DirectPose(X_PB0, theta).linear();
  const Vec3 v_origin = R0 * theta_dot.head<3>();
  const Vec3 v_com = v_origin + w.cross(R * inertia.com_B);
  const Mat3 I_c = R * inertia.R_BI * inertia.principal_moments.asDiagonal() *
                   inertia.R_BI.transpose() * R.transpose();
  return 0.5 * inertia.mass * v_com.squaredNorm() + 0.5 * w.dot(I_c * w);
}

inline double DirectPotentialEnergy(const RigidTransform& X_PB0, const RigidBodyInertia& inertia,
                                    const Vec3& gravity, const Vec6& theta) {
  return -inertia.mass * gravity.dot(DirectPose(X_PB0, theta) * inertia.com_B);
}

}  // namespace biomorph::testing
