// The virtual chain (virtual_chain.h, eqs. 2.1-2.6): forward kinematics against the Euler XYZ
// closed form, the body Jacobian against finite differences and closed forms.
#include "plugin/geometry/virtual_chain.h"

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "tests/geometry/test_util.h"

namespace biomorph {
namespace {

using testing_geometry::Random;

Vec6 RandomTheta(Random& random) {
  Vec6 theta;
  theta << random.Vector(1.0), random.Uniform(-3.0, 3.0), random.Uniform(-1.5, 1.5),
      random.Uniform(-3.0, 3.0);
  return theta;
}

// g0 * Translation(x, y, z) * Rx(alpha) Ry(beta) Rz(gamma), built without se3.h.
RigidTransform EulerXyzPose(const RigidTransform& g0, const Vec6& theta) {
  RigidTransform local = RigidTransform::Identity();
  local.translation() = theta.head<3>();
  local.linear() = (Eigen::AngleAxisd(theta(3), Vec3::UnitX()) *
                    Eigen::AngleAxisd(theta(4), Vec3::UnitY()) *
                    Eigen::AngleAxisd(theta(5), Vec3::UnitZ()))
                       .toRotationMatrix();
  return g0 * local;
}

TEST(VirtualChain, JointTwistsAreThreePrismaticThenThreeRevolute) {
  const auto& xi = VirtualChain::JointTwists();
  for (int j = 0; j < 6; ++j) {
    Vec6 expected = Vec6::Zero();
    expected(j) = 1.0;  // (v, w): j < 3 prismatic along e_j, j >= 3 revolute about e_{j-3}
    EXPECT_EQ(xi[j], expected) << "joint " << j;
  }
}

TEST(VirtualChain, ForwardKinematicsIsTranslationThenEulerXyz) {
  Random random(21);
  for (int i = 0; i < 50; ++i) {
    const RigidTransform g0 = (i == 0) ? RigidTransform::Identity() : random.Pose(1.0);
    const VirtualChain chain(g0);
    EXPECT_EQ(chain.reference_pose().matrix(), g0.matrix());
    const Vec6 theta = RandomTheta(random);
    const RigidTransform g = chain.ForwardKinematics(theta);
    EXPECT_LT((g.matrix() - EulerXyzPose(g0, theta).matrix()).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((chain.ForwardKinematics(Vec6::Zero()).matrix() - g0.matrix()).cwiseAbs().maxCoeff(),
              1e-15);
  }
}

// Column j of J^B is the body twist g^-1 dg/dtheta_j: central differences of
// LogSE3(g(theta)^-1 g(theta +- h e_j)) / h.
TEST(VirtualChain, BodyJacobianMatchesFiniteDifferences) {
  Random random(22);
  const double h = 1e-6;
  for (int i = 0; i < 30; ++i) {
    const VirtualChain chain(random.Pose(1.0));
    const Vec6 theta = RandomTheta(random);
    const RigidTransform g_inv = chain.ForwardKinematics(theta).inverse();
    const Mat6 jacobian = chain.BodyJacobian(theta);
    for (int j = 0; j < 6; ++j) {
      const Vec6 e = Vec6::Unit(j);
      const Vec6 forward = LogSE3(g_inv * chain.ForwardKinematics(theta + h * e));
      const Vec6 backward = LogSE3(g_inv * chain.ForwardKinematics(theta - h * e));
      const Vec6 column = (forward - backward) / (2 * h);
      EXPECT_LT((jacobian.col(j) - column).norm(), 1e-8)
          << "theta = " << theta.transpose() << " column " << j << "\n"
          << jacobian.col(j).transpose() << "\n" << column.transpose();
    }
  }
}

TEST(VirtualChain, BodyJacobianAtZeroIsThePlainTwists) {
  const auto& xi = VirtualChain::JointTwists();
  Random random(23);
  for (int i = 0; i < 5; ++i) {
    const VirtualChain chain(random.Pose(1.0));  // the reference pose does not enter J^B
    const Mat6 jacobian = chain.BodyJacobian(Vec6::Zero());
    for (int j = 0; j < 6; ++j) EXPECT_EQ(Vec6(jacobian.col(j)), xi[j]) << "column " << j;
  }
}

// Closed form for Euler XYZ: with R = Rx Ry Rz, the body velocity of the origin is R^T (x', y', z')
// and the body angular velocity (Ry Rz)^T e_x alpha' + Rz^T e_y beta' + e_z gamma'.
TEST(VirtualChain, BodyJacobianMatchesTheEulerXyzClosedForm) {
  Random random(24);
  for (int i = 0; i < 30; ++i) {
    const VirtualChain chain(random.Pose(1.0));
    const Vec6 theta = RandomTheta(random);
    const Mat3 Rx = Eigen::AngleAxisd(theta(3), Vec3::UnitX()).toRotationMatrix();
    const Mat3 Ry = Eigen::AngleAxisd(theta(4), Vec3::UnitY()).toRotationMatrix();
    const Mat3 Rz = Eigen::AngleAxisd(theta(5), Vec3::UnitZ()).toRotationMatrix();
    Mat6 expected = Mat6::Zero();
    expected.topLeftCorner<3, 3>() = (Rx * Ry * Rz).transpose();
    expected.block<3, 1>(3, 3) = (Ry * Rz).transpose() * Vec3::UnitX();
    expected.block<3, 1>(3, 4) = Rz.transpose() * Vec3::UnitY();
    expected.block<3, 1>(3, 5) = Vec3::UnitZ();
    EXPECT_LT((chain.BodyJacobian(theta) - expected).cwiseAbs().maxCoeff(), 1e-14);
  }
}

// The body twist mapped by Ad_g is the spatial twist dg g^-1 (eq. 1.19 with eq. 2.4).
TEST(VirtualChain, AdjointOfTheBodyJacobianIsTheSpatialJacobian) {
  Random random(25);
  const double h = 1e-6;
  for (int i = 0; i < 10; ++i) {
    const VirtualChain chain(random.Pose(1.0));
    const Vec6 theta = RandomTheta(random), theta_dot = random.Twist(1.0, 1.0);
    const RigidTransform g = chain.ForwardKinematics(theta);
    const Vec6 spatial = Adjoint(g) * chain.BodyJacobian(theta) * theta_dot;
    const Vec6 fd = (LogSE3(chain.ForwardKinematics(theta + h * theta_dot) * g.inverse()) -
                     LogSE3(chain.ForwardKinematics(theta - h * theta_dot) * g.inverse())) /
                    (2 * h);
    EXPECT_LT((spatial - fd).norm(), 1e-7);
  }
}

}  // namespace
}  // namespace biomorph
