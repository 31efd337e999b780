// See free_joint_dynamics.h.
#include "controller/dynamics/free_joint_dynamics.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/LU>

#include "plugin/geometry/se3.h"

namespace biomorph {

const char* ToString(FreeJointStatus status) {
  switch (status) {
    case FreeJointStatus::kOk: return "ok";
    case FreeJointStatus::kNonFinite: return "non-finite free-joint state";
    case FreeJointStatus::kZeroQuaternion: return "zero quaternion";
    case FreeJointStatus::kEulerSingular: return "Euler XYZ singularity (cos beta ~ 0)";
  }
  return "unknown";
}

Vec3 EulerXYZFromRotation(const Mat3& R) {
  // R = Rx(a) Ry(b) Rz(g): R02 = sin b, R12 = -sin a cos b, R22 = cos a cos b,
  // R01 = -cos b sin g, R00 = cos b cos g.
  const double cos_beta = std::hypot(R(1, 2), R(2, 2));
  const double beta = std::atan2(R(0, 2), cos_beta);
  if (cos_beta < 1e-12) {
    // Gimbal lock: R = Rx(a) Ry(+-pi/2) Rz(g) depends on a +- g only; take g = 0.
    return Vec3(std::atan2(R(2, 1), R(1, 1)), beta, 0.0);
  }
  return Vec3(std::atan2(-R(1, 2), R(2, 2)), beta, std::atan2(-R(0, 1), R(0, 0)));
}

FreeJointDynamics::FreeJointDynamics(const RigidBodyInertia& inertia, const Vec3& gravity_W,
                                     const RigidTransform& X_WB0, double min_cos_beta)
    : dynamics_(VirtualChain(X_WB0), inertia, gravity_W), min_cos_beta_(min_cos_beta) {
  if (!(min_cos_beta > 0.0 && min_cos_beta < 1.0)) {
    throw std::invalid_argument("FreeJointDynamics: min_cos_beta must be in (0, 1), got " +
                                std::to_string(min_cos_beta));
  }
  if (!X_WB0.matrix().allFinite()) {
    throw std::invalid_argument("FreeJointDynamics: reference pose X_WB0 must be finite");
  }
}

FreeJointStatus FreeJointDynamics::ChainState(const FreeJointPosition& qpos, const Vec6& qvel,
                                              Vec6* theta, Vec6* theta_dot) const {
  theta->setZero();
  theta_dot->setZero();
  if (!qpos.allFinite() || !qvel.allFinite()) return FreeJointStatus::kNonFinite;
  Eigen::Quaterniond quat(qpos[3], qpos[4], qpos[5], qpos[6]);
  const double norm = quat.norm();
  if (norm < 1e-12) return FreeJointStatus::kZeroQuaternion;
  quat.coeffs() /= norm;
  RigidTransform X_WB = RigidTransform::Identity();
  X_WB.linear() = quat.toRotationMatrix();
  X_WB.translation() = qpos.head<3>();
  // g_WB = X_WB0 Trans(x, y, z) R_xyz.
  const RigidTransform X_rel = dynamics_.chain().reference_pose().inverse() * X_WB;
  Vec6 angles_and_position;
  angles_and_position.head<3>() = X_rel.translation();
  angles_and_position.tail<3>() = EulerXYZFromRotation(X_rel.linear());
  *theta = angles_and_position;
  if (std::abs(std::cos((*theta)[4])) < min_cos_beta_) return FreeJointStatus::kEulerSingular;
  const Mat6 H = VelocityMap(*theta);
  *theta_dot = H.partialPivLu().solve(qvel);
  return FreeJointStatus::kOk;
}

FreeJointPosition FreeJointDynamics::PositionFromChain(const Vec6& theta) const {
  const RigidTransform X_WB = dynamics_.chain().ForwardKinematics(theta);
  const Eigen::Quaterniond quat(X_WB.linear());
  FreeJointPosition qpos;
  qpos << X_WB.translation(), quat.w(), quat.x(), quat.y(), quat.z();
  return qpos;
}

Mat6 FreeJointDynamics::VelocityMap(const Vec6& theta) const {
  const RigidTransform X_WB = dynamics_.chain().ForwardKinematics(theta);
  Mat6 H = dynamics_.chain().BodyJacobian(theta);
  H.topRows<3>() = X_WB.linear() * H.topRows<3>();
  return H;
}

FreeJointStatus FreeJointDynamics::Evaluate(const FreeJointPosition& qpos, const Vec6& qvel,
                                            Mat6* M, Vec6* bias) const {
  M->setZero();
  bias->setZero();
  Vec6 theta, theta_dot;
  const FreeJointStatus status = ChainState(qpos, qvel, &theta, &theta_dot);
  if (status != FreeJointStatus::kOk) return status;
  return EvaluateChain(theta, theta_dot, M, bias);
}

FreeJointStatus FreeJointDynamics::EvaluateChain(const Vec6& theta, const Vec6& theta_dot,
                                                 Mat6* M, Vec6* bias) const {
  M->setZero();
  bias->setZero();
  if (!theta.allFinite() || !theta_dot.allFinite()) return FreeJointStatus::kNonFinite;
  if (std::abs(std::cos(theta[4])) < min_cos_beta_) return FreeJointStatus::kEulerSingular;
  VirtualChainDynamics::Terms terms;
  dynamics_.Evaluate(theta, theta_dot, &terms);
  const Mat3& R = terms.X_PB.linear();
  // H = blockdiag(R, I) J_B and H' theta'.
  Mat6 H = terms.J_B;
  H.topRows<3>() = R * terms.J_B.topRows<3>();
  const Vec6 twist = terms.J_B * theta_dot;  // (v_B, w_B)
  Vec6 H_dot_theta_dot;
  H_dot_theta_dot.head<3>() = R * (twist.tail<3>().cross(twist.head<3>()) + terms.Jdot_thetadot.head<3>());
  H_dot_theta_dot.tail<3>() = terms.Jdot_thetadot.tail<3>();
  const Mat6 H_inv = H.partialPivLu().inverse();  // |cos beta| >= min_cos_beta: well defined
  Mat6 M_u = H_inv.transpose() * terms.M * H_inv;
  M_u = 0.5 * (M_u + M_u.transpose());
  *M = M_u;
  *bias = H_inv.transpose() * (terms.C * theta_dot + terms.N) - M_u * H_dot_theta_dot;
  return FreeJointStatus::kOk;
}

}  // namespace biomorph
