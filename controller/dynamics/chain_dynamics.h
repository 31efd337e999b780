// Dynamics of one free body as the thesis's six-virtual-joint chain (thesis 2.8, eqs. 2.49-2.61):
//   M(theta) theta'' + C(theta, theta') theta' + N(theta) = F_theta
// in the chain's coordinates theta = [x y z alpha beta gamma] (plugin/geometry/virtual_chain.h:
// g_PB(theta) = g_PB(0) Trans(x, y, z) Rx(alpha) Ry(beta) Rz(gamma)), F_theta the generalized
// force dual to theta'.
//
// Formulation (Murray-Li-Sastry ch. 4, as eqs. 2.51-2.61 use it): the chain's joint twists in the
// palm frame P at the reference configuration are xi_j = Ad_{g_PB(0)} xi_j^B (xi_j^B from
// VirtualChain::JointTwists(), which are relative to the reference body frame), so that
// g_PB(theta) = exp(xi_1 theta_1) ... exp(xi_6 theta_6) g_PB(0). With
//   A_ij = Ad^-1_{exp(xi_{j+1} theta_{j+1}) ... exp(xi_i theta_i)} (i > j), I (i = j), 0 (i < j)
//                                                                               (eq. 2.52)
//   M'_l = Ad^-T_{g_PB(0)} M_l Ad^-1_{g_PB(0)}, the transformed inertia            (eq. 2.53)
// and only the last virtual link massive (M_1..M_5 = 0, M_6 the body's spatial inertia in B):
//   M_ij     = sum_{l >= max(i,j)} xi_i^T A_li^T M'_l A_lj xi_j                      (eq. 2.51)
//   dM_ij/dtheta_k = sum_l [A_ki xi_i, xi_k]^T A_lk^T M'_l A_lj xi_j
//                        + xi_i^T A_li^T M'_l A_lk [A_kj xi_j, xi_k]                (eq. 2.56;
//                    the thesis's extraction repeats [A_ki xi_i, xi_k] in the second term)
//   C_ij     = 1/2 sum_k (dM_ij/dtheta_k + dM_ik/dtheta_j - dM_kj/dtheta_i) theta'_k (eq. 2.55)
//   [xi1, xi2] = (xi1^ xi2^ - xi2^ xi1^)^v                                          (eq. 2.57)
//   V        = -m g . p_com(theta) (eq. 2.59: m g h, "kinetic" in the extraction is a slip)
//   N_j      = dV/dtheta_j, via dH/dtheta_j = e^.. e^{xi_{j-1}..} xi_j^ e^{xi_j theta_j} .. g(0)
//                                                                          (eqs. 2.58-2.61)
// C is the Christoffel form: M' - 2 C is skew (tests/dynamics check it, and compare M and
// C theta' + N with MuJoCo's mass matrix and qfrc_bias).
//
// Singularity: the chain is an Euler XYZ parametrisation; at beta = +-pi/2 (cos beta = 0) the
// rotational columns of the Jacobian become dependent and M is singular. Nothing here divides by
// cos beta, so M, C and N stay finite there; the map to MuJoCo's coordinates
// (free_joint_dynamics.h) is what needs cos beta away from 0.
//
// No allocation (fixed-size Eigen only).
#pragma once

#include <array>

#include "controller/dynamics/spatial_inertia.h"
#include "plugin/geometry/types.h"
#include "plugin/geometry/virtual_chain.h"

namespace biomorph {

class VirtualChainDynamics {
 public:
  // The body's mass properties in the chain's end frame B, gravity in P (m/s^2). Validates the
  // inertia (throws std::invalid_argument) and the gravity (finite).
  VirtualChainDynamics(const VirtualChain& chain, const RigidBodyInertia& inertia,
                       const Vec3& gravity_P);

  struct Terms {
    RigidTransform X_PB;  // g_PB(theta), eq. 2.3
    Mat6 J_B;             // body Jacobian J^B_PB(theta) (eq. 2.5)
    Vec6 Jdot_thetadot;   // (d/dt J^B_PB) theta'
    Mat6 M;               // eq. 2.51
    Mat6 C;               // eq. 2.55
    Vec6 N;               // eq. 2.58
  };
  // Everything at (theta, theta'), sharing the A_ij.
  void Evaluate(const Vec6& theta, const Vec6& theta_dot, Terms* terms) const;

  Mat6 Inertia(const Vec6& theta) const;                                  // eq. 2.51
  std::array<Mat6, 6> InertiaDerivatives(const Vec6& theta) const;       // eq. 2.56, [k] = dM/dtheta_k
  Mat6 Coriolis(const Vec6& theta, const Vec6& theta_dot) const;         // eq. 2.55
  Vec6 Gravity(const Vec6& theta) const;                                  // eq. 2.58-2.61
  double PotentialEnergy(const Vec6& theta) const;                        // eq. 2.59
  double KineticEnergy(const Vec6& theta, const Vec6& theta_dot) const;  // 1/2 theta'^T M theta'

  const VirtualChain& chain() const { return chain_; }
  const RigidBodyInertia& inertia() const { return inertia_; }
  const Vec3& gravity() const { return gravity_; }
  // The joint twists xi_j in P at the reference configuration.
  const std::array<Vec6, 6>& SpatialTwists() const { return xi_; }
  // M'_6 (eq. 2.53).
  const Mat6& TransformedLinkInertia() const { return M_prime_; }

 private:
  struct Products {
    std::array<RigidTransform, 6> E;         // exp(xi_j theta_j)
    std::array<std::array<Mat6, 6>, 6> A;    // A[i][j] = A_ij, eq. 2.52
    std::array<Vec6, 6> column;              // A_6j xi_j
    std::array<std::array<Vec6, 6>, 6> D;    // D[k][j] = A_6k [A_kj xi_j, xi_k]
  };
  void ComputeProducts(const Vec6& theta, bool derivatives, Products* p) const;
  static Mat6 InertiaFrom(const Products& p, const Mat6& M_prime);
  static std::array<Mat6, 6> DerivativesFrom(const Products& p, const Mat6& M_prime);
  Mat6 CoriolisFrom(const Products& p, const Vec6& theta_dot) const;
  Vec6 GravityFrom(const Products& p) const;

  VirtualChain chain_;
  RigidBodyInertia inertia_;
  Vec3 gravity_;
  std::array<Vec6, 6> xi_;
  Mat6 M_prime_;
  Mat6 ad_inv_g0_;  // Ad^-1_{g_PB(0)}
};

}  // namespace biomorph
