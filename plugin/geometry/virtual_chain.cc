// The six-virtual-joint chain of one free body (thesis 2.3, eqs. 2.1-2.6). See virtual_chain.h.
#include "plugin/geometry/virtual_chain.h"

#include "plugin/geometry/se3.h"

namespace biomorph {

namespace {

std::array<Vec6, 6> MakeJointTwists() {
  // Eq. 2.2: prismatic along x, y, z (v = e_i, w = 0), then revolute about x, y, z through the
  // origin of the body frame in its reference configuration (v = 0, w = e_i).
  std::array<Vec6, 6> twists;
  for (int j = 0; j < 6; ++j) twists[j] = Vec6::Unit(j);
  return twists;
}

}  // namespace

VirtualChain::VirtualChain(const RigidTransform& X_PB0) : X_PB0_(X_PB0) {}

const std::array<Vec6, 6>& VirtualChain::JointTwists() {
  static const std::array<Vec6, 6> twists = MakeJointTwists();
  return twists;
}

// Eq. 2.3: g_PB(theta) = g_PB(0) exp(xi_1 theta_1) ... exp(xi_6 theta_6)
//        = g_PB(0) Trans(x, y, z) Rx(alpha) Ry(beta) Rz(gamma).
RigidTransform VirtualChain::ForwardKinematics(const Vec6& theta) const {
  const std::array<Vec6, 6>& xi = JointTwists();
  RigidTransform g = X_PB0_;
  for (int j = 0; j < 6; ++j) g = g * ExpTwist(xi[j], theta[j]);
  return g;
}

// Eq. 2.5 for the body-frame product of eq. 2.3 (g_PB(0) on the left):
//   g^-1 dg/dtheta_j = Ad^-1_{exp(xi_j theta_j) ... exp(xi_6 theta_6)} xi_j,
// so g_PB(0) does not enter the body Jacobian (tests/geometry check it against finite differences).
Mat6 VirtualChain::BodyJacobian(const Vec6& theta) const {
  const std::array<Vec6, 6>& xi = JointTwists();
  Mat6 jacobian;
  RigidTransform tail = RigidTransform::Identity();  // exp(xi_j theta_j) ... exp(xi_6 theta_6)
  for (int j = 5; j >= 0; --j) {
    tail = ExpTwist(xi[j], theta[j]) * tail;
    jacobian.col(j) = AdjointInverse(tail) * xi[j];
  }
  return jacobian;
}

}  // namespace biomorph
