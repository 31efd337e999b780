// The virtual-chain dynamics of one free body (chain_dynamics.h) mapped to MuJoCo's
// free-joint coordinates, so that it can stand in for (and be tested against) mj_fullM and
// qfrc_bias. MuJoCo-free: the caller copies qpos/qvel in (Eigen::Map over d->qpos + jnt_qposadr).
//
// MuJoCo's free joint (checked by tests/dynamics against MuJoCo itself):
//   qpos = (p_WB, q_WB): the position of the body frame's origin in the world and its orientation
//          as a unit quaternion (w, x, y, z);
//   qvel = (v_WB, w_B): the velocity of the body frame's origin in world axes, and the angular
//          velocity in the body frame's own axes.
// The body frame is the frame of <body pos quat>, not the inertial frame: the centre of mass and
// principal axes sit at body_ipos / body_iquat in it (RigidBodyInertia::com_B, R_BI), so the mass
// matrix has off-diagonal blocks m R c^ and the linear velocity is not the centre of mass's.
//
// The chain: P = world, end frame B = the MuJoCo body frame, reference pose X_WB0 (theta = 0):
// g_WB(theta) = X_WB0 Trans(x, y, z) Rx(alpha) Ry(beta) Rz(gamma). With V^B = J_B theta' the body
// twist (v_B, w_B), qvel = H theta', H = blockdiag(R_WB, I3) J_B(theta). Kinetic energy and power
// are invariant, so (u = qvel, F_u the generalized force dual to it, F_theta = H^T F_u):
//   M_u    = H^-T M H^-1
//   bias_u = H^-T (C theta' + N) - M_u (H' theta')
//   H' theta' = blockdiag(R_WB w_B^, 0) J_B theta' + blockdiag(R_WB, I3) J_B' theta'.
// Singularity: H is singular at cos(beta) = 0 (Euler XYZ gimbal lock). States with
// |cos beta| < min_cos_beta are refused with kEulerSingular (outputs zero, never NaN). Choosing
// X_WB0 near the body's working orientation keeps beta small (beta is measured from X_WB0).
#pragma once

#include "controller/dynamics/chain_dynamics.h"
#include "controller/dynamics/spatial_inertia.h"
#include "plugin/geometry/types.h"

namespace biomorph {

using FreeJointPosition = Eigen::Matrix<double, 7, 1>;  // MuJoCo qpos layout: x y z qw qx qy qz

enum class FreeJointStatus {
  kOk,
  kNonFinite,       // NaN or infinity in qpos, qvel, theta or theta'
  kZeroQuaternion,  // the quaternion has (nearly) zero norm
  kEulerSingular,   // |cos beta| < min_cos_beta: Euler XYZ gimbal lock
};
const char* ToString(FreeJointStatus status);

// (alpha, beta, gamma) with R = Rx(alpha) Ry(beta) Rz(gamma), beta in [-pi/2, pi/2]; at
// cos(beta) = 0 only alpha + gamma (or alpha - gamma) is defined and gamma = 0 is returned.
Vec3 EulerXYZFromRotation(const Mat3& R);

class FreeJointDynamics {
 public:
  static constexpr double kDefaultMinCosBeta = 1e-3;

  // Throws std::invalid_argument for invalid inertia, non-finite gravity, or min_cos_beta outside
  // (0, 1).
  FreeJointDynamics(const RigidBodyInertia& inertia, const Vec3& gravity_W,
                    const RigidTransform& X_WB0 = RigidTransform::Identity(),
                    double min_cos_beta = kDefaultMinCosBeta);

  const VirtualChainDynamics& chain_dynamics() const { return dynamics_; }

  // theta, theta' from qpos, qvel (the quaternion is normalised first).
  FreeJointStatus ChainState(const FreeJointPosition& qpos, const Vec6& qvel, Vec6* theta,
                             Vec6* theta_dot) const;
  // qpos of the chain configuration theta.
  FreeJointPosition PositionFromChain(const Vec6& theta) const;
  // H(theta): qvel = H theta'.
  Mat6 VelocityMap(const Vec6& theta) const;

  // M and bias = C theta' + N of the chain, in MuJoCo's coordinates (the free joint's 6x6 block of
  // mj_fullM and its 6 entries of qfrc_bias).
  FreeJointStatus Evaluate(const FreeJointPosition& qpos, const Vec6& qvel, Mat6* M,
                           Vec6* bias) const;
  FreeJointStatus EvaluateChain(const Vec6& theta, const Vec6& theta_dot, Mat6* M,
                                Vec6* bias) const;

 private:
  VirtualChainDynamics dynamics_;
  double min_cos_beta_;
};

}  // namespace biomorph
