// The virtual-chain dynamics (thesis 2.8, eqs. 2.49-2.61) against energies written without the
// POE code, finite differences, the Christoffel structure and energy conservation; the free-joint
// coordinate maps (round trips, singularity status).
#include "controller/dynamics/chain_dynamics.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "controller/dynamics/free_joint_dynamics.h"
#include "controller/dynamics/spatial_inertia.h"
#include "plugin/geometry/se3.h"
#include "tests/dynamics/dynamics_test_util.h"

namespace biomorph {
namespace {

using testing::DirectKineticEnergy;
using testing::DirectPose;
using testing::DirectPotentialEnergy;
using testing::RandomInertia;
using testing::RandomPose;
using testing::RandomTheta;
using testing::RandomVector6;

const Vec3 kGravity(0.3, -0.5, -9.81);

// Reference poses: the identity (theta = MuJoCo's position + Euler angles) and a random one.
std::vector<RigidTransform> ReferencePoses(std::mt19937& rng) {
  return {RigidTransform::Identity(), RandomPose(rng), RandomPose(rng)};
}

TEST(SpatialInertiaTest, ClosedFormAndEnergy) {
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const RigidBodyInertia inertia = RandomInertia(rng);
    const Mat6 M = SpatialInertia(inertia);
    const Mat3 c_hat = Hat(inertia.com_B);
    const Mat3 I_c = inertia.R_BI * inertia.principal_moments.asDiagonal() * inertia.R_BI.transpose();
    Mat6 expected;
    expected << inertia.mass * Mat3::Identity(), -inertia.mass * c_hat,  //
        inertia.mass * c_hat, I_c - inertia.mass * c_hat * c_hat;
    EXPECT_LT((M - expected).norm(), 1e-12 * expected.norm());
    // Energy of a body twist (v, w) in B: 1/2 m |v + w x c|^2 + 1/2 w^T I_c w.
    const Vec6 V = RandomVector6(rng);
    const Vec3 v_com = V.head<3>() + V.tail<3>().cross(inertia.com_B);
    const double T = 0.5 * inertia.mass * v_com.squaredNorm() + 0.5 * V.tail<3>().dot(I_c * V.tail<3>());
    EXPECT_NEAR(0.5 * V.dot(M * V), T, 1e-12 * T);
  }
}

TEST(SpatialInertiaTest, InvalidInertiaThrowsNamingTheField) {
  RigidBodyInertia inertia;
  inertia.mass = -1.0;
  try {
    ValidateInertia(inertia, "finger");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& error) {
    EXPECT_NE(std::string(error.what()).find("inertia of finger: mass"), std::string::npos) << error.what();
  }
  inertia.mass = 1.0;
  inertia.principal_moments = Vec3(0.1, std::nan(""), 0.1);
  EXPECT_THROW(ValidateInertia(inertia), std::invalid_argument);
  inertia.principal_moments = Vec3(0.1, 0.1, 0.1);
  inertia.R_BI = -Mat3::Identity();
  EXPECT_THROW(ValidateInertia(inertia), std::invalid_argument);
  inertia.R_BI = Mat3::Identity();
  EXPECT_NO_THROW(ValidateInertia(inertia));
  EXPECT_THROW(VirtualChainDynamics(VirtualChain(), inertia, Vec3(0, 0, NAN)), std::invalid_argument);
}

TEST(VirtualChainDynamicsTest, InertiaMatchesKineticEnergyFromBodyVelocities) {
  std::mt19937 rng(2);
  for (const RigidTransform& X0 : ReferencePoses(rng)) {
    for (int trial = 0; trial < 10; ++trial) {
      const RigidBodyInertia inertia = RandomInertia(rng);
      const VirtualChain chain(X0);
      const VirtualChainDynamics dynamics(chain, inertia, kGravity);
      const Vec6 theta = RandomTheta(rng);
      const Mat6 M = dynamics.Inertia(theta);
      // M from the energy by polarisation: T(e_i + e_j) - T(e_i) - T(e_j) = M_ij.
      Mat6 M_energy;
      for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 6; ++j) {
          const Vec6 ei = Vec6::Unit(i), ej = Vec6::Unit(j);
          M_energy(i, j) = DirectKineticEnergy(X0, inertia, theta, ei + ej) -
                           DirectKineticEnergy(X0, inertia, theta, ei) -
                           DirectKineticEnergy(X0, inertia, theta, ej);
        }
      }
      EXPECT_LT((M - M_energy).norm(), 1e-12 * M.norm());
      const Vec6 theta_dot = RandomVector6(rng);
      EXPECT_NEAR(dynamics.KineticEnergy(theta, theta_dot),
                  DirectKineticEnergy(X0, inertia, theta, theta_dot),
                  1e-12 * DirectKineticEnergy(X0, inertia, theta, theta_dot));
      // Same as J_B^T M_B J_B with the geometry part's body Jacobian.
      const Mat6 J = chain.BodyJacobian(theta);
      EXPECT_LT((M - J.transpose() * SpatialInertia(inertia) * J).norm(), 1e-12 * M.norm());
    }
  }
}

TEST(VirtualChainDynamicsTest, InertiaDerivativesMatchFiniteDifferences) {
  std::mt19937 rng(3);
  for (const RigidTransform& X0 : ReferencePoses(rng)) {
    const VirtualChainDynamics dynamics(VirtualChain(X0), RandomInertia(rng), kGravity);
    for (int trial = 0; trial < 5; ++trial) {
      const Vec6 theta = RandomTheta(rng);
      const std::array<Mat6, 6> dM = dynamics.InertiaDerivatives(theta);
      const double h = 1e-5;
      for (int k = 0; k < 6; ++k) {
        const Mat6 fd = (dynamics.Inertia(theta + h * Vec6::Unit(k)) -
                         dynamics.Inertia(theta - h * Vec6::Unit(k))) / (2 * h);
        EXPECT_LT((dM[k] - fd).norm(), 1e-8 * (1.0 + dM[k].norm())) << "k = " << k;
      }
    }
  }
}

TEST(VirtualChainDynamicsTest, GravityIsGradientOfPotential) {
  std::mt19937 rng(4);
  for (const RigidTransform& X0 : ReferencePoses(rng)) {
    const RigidBodyInertia inertia = RandomInertia(rng);
    const VirtualChainDynamics dynamics(VirtualChain(X0), inertia, kGravity);
    for (int trial = 0; trial < 5; ++trial) {
      const Vec6 theta = RandomTheta(rng);
      EXPECT_NEAR(dynamics.PotentialEnergy(theta), DirectPotentialEnergy(X0, inertia, kGravity, theta),
                  1e-12 * (1 + std::abs(dynamics.PotentialEnergy(theta))));
      const Vec6 N = dynamics.Gravity(theta);
      Vec6 fd;
      const double h = 1e-6;
      for (int j = 0; j < 6; ++j) {
        fd[j] = (DirectPotentialEnergy(X0, inertia, kGravity, theta + h * Vec6::Unit(j)) -
                 DirectPotentialEnergy(X0, inertia, kGravity, theta - h * Vec6::Unit(j))) / (2 * h);
      }
      EXPECT_LT((N - fd).norm(), 1e-7 * (1 + N.norm()));
    }
  }
}

TEST(VirtualChainDynamicsTest, CoriolisIsChristoffelAndSatisfiesLagrange) {
  std::mt19937 rng(5);
  for (const RigidTransform& X0 : ReferencePoses(rng)) {
    const RigidBodyInertia inertia = RandomInertia(rng);
    const VirtualChainDynamics dynamics(VirtualChain(X0), inertia, kGravity);
    for (int trial = 0; trial < 5; ++trial) {
      const Vec6 theta = RandomTheta(rng), theta_dot = RandomVector6(rng);
      const Mat6 C = dynamics.Coriolis(theta, theta_dot);
      const std::array<Mat6, 6> dM = dynamics.InertiaDerivatives(theta);
      Mat6 M_dot = Mat6::Zero();
      for (int k = 0; k < 6; ++k) M_dot += dM[k] * theta_dot[k];
      // M' - 2 C skew.
      const Mat6 S = M_dot - 2 * C;
      EXPECT_LT((S + S.transpose()).norm(), 1e-10 * (1 + M_dot.norm()));
      // Lagrange: C theta' = M' theta' - dT/dtheta, with dT/dtheta from the direct energy.
      Vec6 dT;
      const double h = 1e-6;
      for (int j = 0; j < 6; ++j) {
        dT[j] = (DirectKineticEnergy(X0, inertia, theta + h * Vec6::Unit(j), theta_dot) -
                 DirectKineticEnergy(X0, inertia, theta - h * Vec6::Unit(j), theta_dot)) / (2 * h);
      }
      const Vec6 lhs = C * theta_dot, rhs = M_dot * theta_dot - dT;
      EXPECT_LT((lhs - rhs).norm(), 1e-7 * (1 + rhs.norm()));
    }
  }
}

TEST(VirtualChainDynamicsTest, EvaluateAgreesWithPiecesAndJacobianRate) {
  std::mt19937 rng(6);
  for (const RigidTransform& X0 : ReferencePoses(rng)) {
    const VirtualChainDynamics dynamics(VirtualChain(X0), RandomInertia(rng), kGravity);
    const Vec6 theta = RandomTheta(rng), theta_dot = RandomVector6(rng);
    VirtualChainDynamics::Terms terms;
    dynamics.Evaluate(theta, theta_dot, &terms);
    EXPECT_LT((terms.M - dynamics.Inertia(theta)).norm(), 1e-14 * terms.M.norm());
    EXPECT_LT((terms.C - dynamics.Coriolis(theta, theta_dot)).norm(), 1e-14 * (1 + terms.C.norm()));
    EXPECT_LT((terms.N - dynamics.Gravity(theta)).norm(), 1e-14 * (1 + terms.N.norm()));
    EXPECT_LT((terms.X_PB.matrix() - DirectPose(X0, theta).matrix()).norm(), 1e-12);
    EXPECT_LT((terms.J_B - dynamics.chain().BodyJacobian(theta)).norm(), 1e-12);
    const double h = 1e-6;
    const Vec6 fd = (dynamics.chain().BodyJacobian(theta + h * theta_dot) -
                     dynamics.chain().BodyJacobian(theta - h * theta_dot)) * theta_dot / (2 * h);
    EXPECT_LT((terms.Jdot_thetadot - fd).norm(), 1e-7 * (1 + fd.norm()));
  }
}

// Unforced motion under gravity conserves T + V: integrate M theta'' = -C theta' - N (RK4).
TEST(VirtualChainDynamicsTest, EnergyIsConservedInFreeMotion) {
  std::mt19937 rng(7);
  const RigidBodyInertia inertia = RandomInertia(rng);
  const VirtualChainDynamics dynamics(VirtualChain(RandomPose(rng)), inertia, kGravity);
  Eigen::Matrix<double, 12, 1> x;
  x << 0.1, -0.2, 0.3, 0.2, -0.1, 0.4, 0.5, 0.0, 1.0, 0.8, -0.6, 1.1;
  auto rate = [&](const Eigen::Matrix<double, 12, 1>& s) {
    VirtualChainDynamics::Terms t;
    const Vec6 q = s.head<6>(), qd = s.tail<6>();
    dynamics.Evaluate(q, qd, &t);
    Eigen::Matrix<double, 12, 1> d;
    d << qd, t.M.ldlt().solve(-t.C * qd - t.N);
    return d;
  };
  auto energy = [&](const Eigen::Matrix<double, 12, 1>& s) {
    const Vec6 q = s.head<6>(), qd = s.tail<6>();
    return dynamics.KineticEnergy(q, qd) + dynamics.PotentialEnergy(q);
  };
  const double E0 = energy(x), T0 = dynamics.KineticEnergy(x.head<6>(), x.tail<6>());
  const double dt = 1e-3;
  double min_cos_beta = 1.0;
  for (int step = 0; step < 1000; ++step) {
    const auto k1 = rate(x), k2 = rate(x + 0.5 * dt * k1), k3 = rate(x + 0.5 * dt * k2),
               k4 = rate(x + dt * k3);
    x += dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
    min_cos_beta = std::min(min_cos_beta, std::cos(x[4]));
  }
  ASSERT_GT(min_cos_beta, 0.3) << "the trajectory came near the Euler singularity";
  EXPECT_NEAR(energy(x), E0, 1e-9 * (std::abs(E0) + T0));
}

TEST(FreeJointDynamicsTest, CoordinateMapsRoundTrip) {
  std::mt19937 rng(8);
  for (const RigidTransform& X0 : ReferencePoses(rng)) {
    const FreeJointDynamics free(RandomInertia(rng), kGravity, X0);
    for (int trial = 0; trial < 10; ++trial) {
      const Vec6 theta = RandomTheta(rng), theta_dot = RandomVector6(rng);
      const FreeJointPosition qpos = free.PositionFromChain(theta);
      const Vec6 qvel = free.VelocityMap(theta) * theta_dot;
      // qvel = (velocity of the body origin in world axes, angular velocity in body axes).
      const RigidTransform X = DirectPose(X0, theta);
      const double h = 1e-6;
      const RigidTransform Xp = DirectPose(X0, theta + h * theta_dot), Xm = DirectPose(X0, theta - h * theta_dot);
      const Vec3 v_fd = (Xp.translation() - Xm.translation()) / (2 * h);
      const Vec3 w_fd = Vee(X.linear().transpose() * (Xp.linear() - Xm.linear()) / (2 * h));
      EXPECT_LT((qvel.head<3>() - v_fd).norm(), 1e-7 * (1 + v_fd.norm()));
      EXPECT_LT((qvel.tail<3>() - w_fd).norm(), 1e-7 * (1 + w_fd.norm()));
      Vec6 theta2, theta_dot2;
      ASSERT_EQ(free.ChainState(qpos, qvel, &theta2, &theta_dot2), FreeJointStatus::kOk);
      // Angles agree modulo 2 pi (alpha, gamma in (-pi, pi], beta in [-pi/2, pi/2] here).
      Vec6 diff = theta2 - theta;
      for (int i = 3; i < 6; ++i) diff[i] = std::remainder(diff[i], 2 * M_PI);
      EXPECT_LT(diff.norm(), 1e-10);
      EXPECT_LT((theta_dot2 - theta_dot).norm(), 1e-9 * (1 + theta_dot.norm()));
    }
  }
}

TEST(FreeJointDynamicsTest, SingularAndInvalidStatesAreReported) {
  std::mt19937 rng(9);
  const FreeJointDynamics free(RandomInertia(rng), kGravity);
  Vec6 theta;
  theta << 0.1, 0.2, 0.3, 0.4, M_PI / 2, -0.3;  // gimbal lock
  const FreeJointPosition qpos = free.PositionFromChain(theta);
  Vec6 t, td;
  EXPECT_EQ(free.ChainState(qpos, Vec6::Ones(), &t, &td), FreeJointStatus::kEulerSingular);
  EXPECT_TRUE(td.allFinite());
  Mat6 M;
  Vec6 bias;
  EXPECT_EQ(free.Evaluate(qpos, Vec6::Ones(), &M, &bias), FreeJointStatus::kEulerSingular);
  EXPECT_TRUE(M.allFinite() && bias.allFinite());
  EXPECT_EQ(free.EvaluateChain(theta, Vec6::Ones(), &M, &bias), FreeJointStatus::kEulerSingular);
  // The angles at the lock still reproduce the rotation.
  const Vec3 angles = EulerXYZFromRotation(DirectPose(RigidTransform::Identity(), theta).linear());
  EXPECT_LT((testing::Rxyz(angles[0], angles[1], angles[2]) -
             DirectPose(RigidTransform::Identity(), theta).linear()).norm(), 1e-9);
  FreeJointPosition zero = qpos;
  zero.tail<4>().setZero();
  EXPECT_EQ(free.Evaluate(zero, Vec6::Ones(), &M, &bias), FreeJointStatus::kZeroQuaternion);
  FreeJointPosition nan = qpos;
  nan[0] = NAN;
  EXPECT_EQ(free.Evaluate(nan, Vec6::Ones(), &M, &bias), FreeJointStatus::kNonFinite);
  EXPECT_THROW(FreeJointDynamics(RandomInertia(rng), kGravity, RigidTransform::Identity(), 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace biomorph
