// Virtual-chain dynamics of one free body (thesis 2.8, eqs. 2.49-2.61). See chain_dynamics.h.
#include "controller/dynamics/chain_dynamics.h"

#include <stdexcept>

#include "plugin/geometry/se3.h"

namespace biomorph {

VirtualChainDynamics::VirtualChainDynamics(const VirtualChain& chain,
                                           const RigidBodyInertia& inertia, const Vec3& gravity_P)
    : chain_(chain), inertia_(inertia), gravity_(gravity_P) {
  ValidateInertia(inertia, "virtual chain body");
  if (!gravity_P.allFinite()) throw std::invalid_argument("virtual chain: gravity must be finite");
  const RigidTransform& g0 = chain.reference_pose();
  const Mat6 ad_g0 = Adjoint(g0);
  for (int j = 0; j < 6; ++j) xi_[j] = ad_g0 * VirtualChain::JointTwists()[j];
  M_prime_ = TransformedInertia(g0, SpatialInertia(inertia));  // eq. 2.53
  ad_inv_g0_ = AdjointInverse(g0);
}

void VirtualChainDynamics::ComputeProducts(const Vec6& theta, bool derivatives,
                                           Products* p) const {
  for (int j = 0; j < 6; ++j) p->E[j] = ExpTwist(xi_[j], theta[j]);
  // Eq. 2.52.
  for (int j = 0; j < 6; ++j) {
    for (int i = 0; i < j; ++i) p->A[i][j].setZero();
    p->A[j][j].setIdentity();
    RigidTransform product = RigidTransform::Identity();  // exp(xi_{j+1} theta_{j+1}) ... exp(xi_i theta_i)
    for (int i = j + 1; i < 6; ++i) {
      product = product * p->E[i];
      p->A[i][j] = AdjointInverse(product);
    }
  }
  for (int j = 0; j < 6; ++j) p->column[j] = p->A[5][j] * xi_[j];
  if (!derivatives) return;
  // d(A_6j xi_j)/dtheta_k = A_6k [A_kj xi_j, xi_k] (zero for k <= j: A_kj = 0 or the bracket of
  // xi_j with itself).
  for (int k = 0; k < 6; ++k) {
    for (int j = 0; j < 6; ++j) {
      if (k <= j) {
        p->D[k][j].setZero();
      } else {
        p->D[k][j] = p->A[5][k] * LieBracket(p->A[k][j] * xi_[j], xi_[k]);
      }
    }
  }
}

Mat6 VirtualChainDynamics::InertiaFrom(const Products& p, const Mat6& M_prime) {
  // Eq. 2.51 with only the last link massive: M_ij = (A_6i xi_i)^T M'_6 (A_6j xi_j).
  Mat6 J;
  for (int j = 0; j < 6; ++j) J.col(j) = p.column[j];
  const Mat6 M = J.transpose() * M_prime * J;
  return 0.5 * (M + M.transpose());
}

std::array<Mat6, 6> VirtualChainDynamics::DerivativesFrom(const Products& p, const Mat6& M_prime) {
  // Eq. 2.56: dM[k](i, j) = D[k][i]^T M' col_j + col_i^T M' D[k][j].
  Mat6 J;
  for (int j = 0; j < 6; ++j) J.col(j) = p.column[j];
  const Mat6 MJ = M_prime * J;
  std::array<Mat6, 6> dM;
  for (int k = 0; k < 6; ++k) {
    Mat6 D;
    for (int j = 0; j < 6; ++j) D.col(j) = p.D[k][j];
    const Mat6 half = D.transpose() * MJ;  // (i, j): D[k][i]^T M' col_j
    dM[k] = half + half.transpose();
  }
  return dM;
}

Mat6 VirtualChainDynamics::CoriolisFrom(const Products& p, const Vec6& theta_dot) const {
  const std::array<Mat6, 6> dM = DerivativesFrom(p, M_prime_);
  // Eq. 2.55.
  Mat6 C;
  for (int i = 0; i < 6; ++i) {
    for (int j = 0; j < 6; ++j) {
      double c = 0.0;
      for (int k = 0; k < 6; ++k) c += (dM[k](i, j) + dM[j](i, k) - dM[i](k, j)) * theta_dot[k];
      C(i, j) = 0.5 * c;
    }
  }
  return C;
}

Vec6 VirtualChainDynamics::GravityFrom(const Products& p) const {
  // Eqs. 2.58-2.61: N_j = dV/dtheta_j, V = -m g . p_com, p_com = H [c; 1],
  // dH/dtheta_j = E_1 ... E_{j-1} xi_j^ E_j ... E_6 g(0).
  std::array<Mat4, 7> prefix, suffix;  // prefix[j] = E_1..E_j (0-based: E_0..E_{j-1}), suffix[j] = E_j..E_5 g0
  prefix[0].setIdentity();
  for (int j = 0; j < 6; ++j) prefix[j + 1] = prefix[j] * p.E[j].matrix();
  suffix[6] = chain_.reference_pose().matrix();
  for (int j = 5; j >= 0; --j) suffix[j] = p.E[j].matrix() * suffix[j + 1];
  Eigen::Vector4d com;
  com << inertia_.com_B, 1.0;
  Vec6 N;
  for (int j = 0; j < 6; ++j) {
    const Eigen::Vector4d dp = prefix[j] * HatTwist(xi_[j]) * suffix[j] * com;
    N[j] = -inertia_.mass * gravity_.dot(dp.head<3>());
  }
  return N;
}

void VirtualChainDynamics::Evaluate(const Vec6& theta, const Vec6& theta_dot, Terms* terms) const {
  Products p;
  ComputeProducts(theta, /*derivatives=*/true, &p);
  RigidTransform X = RigidTransform::Identity();
  for (int j = 0; j < 6; ++j) X = X * p.E[j];
  terms->X_PB = X * chain_.reference_pose();
  Mat6 J;
  Vec6 jdot = Vec6::Zero();
  for (int j = 0; j < 6; ++j) {
    J.col(j) = p.column[j];
    for (int k = 0; k < 6; ++k) jdot += p.D[k][j] * (theta_dot[k] * theta_dot[j]);
  }
  terms->J_B = ad_inv_g0_ * J;
  terms->Jdot_thetadot = ad_inv_g0_ * jdot;
  terms->M = InertiaFrom(p, M_prime_);
  terms->C = CoriolisFrom(p, theta_dot);
  terms->N = GravityFrom(p);
}

Mat6 VirtualChainDynamics::Inertia(const Vec6& theta) const {
  Products p;
  ComputeProducts(theta, /*derivatives=*/false, &p);
  return InertiaFrom(p, M_prime_);
}

std::array<Mat6, 6> VirtualChainDynamics::InertiaDerivatives(const Vec6& theta) const {
  Products p;
  ComputeProducts(theta, /*derivatives=*/true, &p);
  return DerivativesFrom(p, M_prime_);
}

Mat6 VirtualChainDynamics::Coriolis(const Vec6& theta, const Vec6& theta_dot) const {
  Products p;
  ComputeProducts(theta, /*derivatives=*/true, &p);
  return CoriolisFrom(p, theta_dot);
}

Vec6 VirtualChainDynamics::Gravity(const Vec6& theta) const {
  Products p;
  ComputeProducts(theta, /*derivatives=*/false, &p);
  return GravityFrom(p);
}

double VirtualChainDynamics::PotentialEnergy(const Vec6& theta) const {  // eq. 2.59
  const RigidTransform X_PB = chain_.ForwardKinematics(theta);
  return -inertia_.mass * gravity_.dot(X_PB * inertia_.com_B);
}

double VirtualChainDynamics::KineticEnergy(const Vec6& theta, const Vec6& theta_dot) const {
  return 0.5 * theta_dot.dot(Inertia(theta) * theta_dot);
}

}  // namespace biomorph
