// The thesis's six-virtual-joint chain for one free body (thesis 2.3, eqs. 2.1-2.6):
// three prismatic joints along x, y, z, then three revolute joints about x, y, z (Euler XYZ),
// with theta = [x y z alpha beta gamma].
//   g_PB(theta) = g_PB(0) * prod_j exp(xi_j^ theta_j)        (eq. 2.3)
//   V^B_PB = J^B_PB(theta) theta'                              (eq. 2.4)
//   column j of J^B_PB = Ad^{-1}_{exp(xi_j theta_j)...exp(xi_6 theta_6)} xi_j   (eq. 2.5)
#pragma once

#include <array>

#include "plugin/geometry/types.h"

namespace biomorph {

class VirtualChain {
 public:
  // X_PB0 is the reference configuration g_PB(0) of the body frame B in the palm frame P.
  explicit VirtualChain(const RigidTransform& X_PB0 = RigidTransform::Identity());

  // The constant unit twists xi_1..xi_6 of eq. 2.2.
  static const std::array<Vec6, 6>& JointTwists();

  const RigidTransform& reference_pose() const { return X_PB0_; }

  // Forward kinematics g_PB(theta), eq. 2.3.
  RigidTransform ForwardKinematics(const Vec6& theta) const;

  // Body Jacobian J^B_PB(theta) (6x6, twist order (v, w)), eq. 2.5.
  Mat6 BodyJacobian(const Vec6& theta) const;

 private:
  RigidTransform X_PB0_;
};

}  // namespace biomorph
