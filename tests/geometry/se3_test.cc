// Rigid motions (se3.h, thesis 1.2): hat/vee, exponential and logarithm, joint twists
// (eqs. 1.16, 1.17), adjoint and Lie bracket, against independent computations.
#include "plugin/geometry/se3.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "tests/geometry/test_util.h"

namespace biomorph {
namespace {

using testing_geometry::MatrixExp;
using testing_geometry::Random;

constexpr double kPi = 3.141592653589793238462643383279502884;

double PoseError(const RigidTransform& a, const RigidTransform& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

TEST(Se3, HatIsTheCrossProductAndVeeItsInverse) {
  Random random(1);
  for (int i = 0; i < 50; ++i) {
    const Vec3 w = random.Vector(3.0), x = random.Vector(2.0);
    const Mat3 w_hat = Hat(w);
    EXPECT_LT((w_hat * x - w.cross(x)).norm(), 1e-14);
    EXPECT_EQ((w_hat + w_hat.transpose()).norm(), 0.0);  // skew
    EXPECT_EQ(Vee(w_hat), w);
    const Vec6 xi = random.Twist(2.0, 2.0);
    const Mat4 xi_hat = HatTwist(xi);
    EXPECT_EQ(VeeTwist(xi_hat), xi);
    EXPECT_EQ(xi_hat.row(3), Eigen::RowVector4d::Zero());
    EXPECT_EQ(Mat3(xi_hat.topLeftCorner<3, 3>()), Hat(xi.tail<3>()));
    EXPECT_EQ(Vec3(xi_hat.topRightCorner<3, 1>()), Vec3(xi.head<3>()));  // (v, w): linear first
    // xi^ acting on a homogeneous point gives w x p + v (eq. 1.8).
    const Eigen::Vector4d p(x.x(), x.y(), x.z(), 1.0);
    EXPECT_LT(((xi_hat * p).head<3>() - (xi.tail<3>().cross(x) + xi.head<3>())).norm(), 1e-14);
  }
}

TEST(Se3, ExpSO3MatchesAngleAxisAndTheMatrixSeries) {
  Random random(2);
  std::vector<double> angles = {0.0,  1e-12, 1e-8, 1e-5, 0.99e-4,    1.01e-4,
                                1e-3, 0.5,   2.0,  3.0,  kPi - 1e-6, kPi};
  for (double angle : angles) {
    for (int i = 0; i < 10; ++i) {
      const Vec3 axis = random.UnitVector();
      const Mat3 R = ExpSO3(angle * axis);
      const Mat3 reference = Eigen::AngleAxisd(angle, axis).toRotationMatrix();
      EXPECT_LT((R - reference).cwiseAbs().maxCoeff(), 1e-14) << "angle " << angle;
      EXPECT_LT((R - MatrixExp<Mat3>(Hat(angle * axis))).cwiseAbs().maxCoeff(), 1e-13);
      EXPECT_LT((R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff(), 4e-15);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    }
  }
}

TEST(Se3, LogSO3RoundTripIncludingNearZeroAndNearPi) {
  Random random(3);
  std::vector<double> angles = {0.0,           1e-14,      1e-10,      1e-7,       1e-5,
                                0.99e-4,       1.01e-4,    1e-3,       0.1,        1.0,
                                2.5,           3.0,        kPi - 1e-2, kPi - 1e-3, kPi - 1.01e-4,
                                kPi - 0.99e-4, kPi - 1e-5, kPi - 1e-7, kPi - 1e-9, kPi - 1e-12};
  for (double angle : angles) {
    for (int i = 0; i < 20; ++i) {
      const Vec3 w = angle * random.UnitVector();
      const Mat3 R = Eigen::AngleAxisd(angle, w.normalized()).toRotationMatrix();
      const Vec3 log = LogSO3(R);
      SCOPED_TRACE(::testing::Message() << "angle = pi - " << kPi - angle << ", w = "
                                        << w.transpose() << ", log = " << log.transpose());
      EXPECT_LE(log.norm(), kPi + 1e-15);
      // Back to the same rotation (always), and the same vector (below pi, where it is unique).
      EXPECT_LT((ExpSO3(log) - R).cwiseAbs().maxCoeff(), 1e-13);
      if (angle < kPi - 1e-9) {
        EXPECT_LT((log - w).norm(), 1e-12 * (1.0 + angle));
        EXPECT_LT((LogSO3(ExpSO3(w)) - w).norm(), 1e-12 * (1.0 + angle));
      }
    }
  }
}

TEST(Se3, LogSO3AtExactlyPiGivesAnAxisOfTheHalfTurn) {
  Random random(4);
  for (int i = 0; i < 20; ++i) {
    const Vec3 axis = random.UnitVector();
    const Mat3 R = 2.0 * axis * axis.transpose() - Mat3::Identity();  // half turn about axis
    const Vec3 log = LogSO3(R);
    EXPECT_NEAR(log.norm(), kPi, 1e-12);
    EXPECT_NEAR(std::abs(log.normalized().dot(axis)), 1.0, 1e-14);
    EXPECT_LT((ExpSO3(log) - R).cwiseAbs().maxCoeff(), 1e-14);
  }
  // Coordinate half turns: a diagonal matrix with exact zeros off the diagonal.
  for (int k = 0; k < 3; ++k) {
    Mat3 R = -Mat3::Identity();
    R(k, k) = 1.0;
    const Vec3 log = LogSO3(R);
    EXPECT_NEAR(std::abs(log(k)), kPi, 1e-15);
    EXPECT_LT((ExpSO3(log) - R).cwiseAbs().maxCoeff(), 1e-15);
  }
}

TEST(Se3, ExpSE3MatchesTheMatrixExponentialOfTheTwist) {
  Random random(5);
  for (double w_scale : {0.0, 1e-9, 1e-5, 0.5, 1.7}) {
    for (int i = 0; i < 20; ++i) {
      const Vec6 xi = random.Twist(1.5, w_scale);
      const RigidTransform g = ExpSE3(xi);
      const Mat4 reference = MatrixExp<Mat4>(HatTwist(xi));
      EXPECT_LT((g.matrix() - reference).cwiseAbs().maxCoeff(), 1e-13) << xi.transpose();
    }
  }
}

TEST(Se3, LogSE3AndExpSE3AreInverse) {
  Random random(6);
  for (double w_scale : {0.0, 1e-12, 1e-6, 1e-4, 0.3, 1.0, 1.7}) {
    for (int i = 0; i < 30; ++i) {
      const Vec6 xi = random.Twist(2.0, w_scale);  // |w| <= 1.7 sqrt3 < pi
      const Vec6 back = LogSE3(ExpSE3(xi));
      EXPECT_LT((back - xi).norm(), 1e-12 * (1.0 + xi.norm())) << xi.transpose();
    }
  }
  for (int i = 0; i < 100; ++i) {
    const RigidTransform g = random.Pose(2.0);
    EXPECT_LT(PoseError(ExpSE3(LogSE3(g)), g), 1e-12);
  }
  // Rotation angles close to pi.
  for (double delta : {1e-2, 1e-4, 1e-6}) {
    for (int i = 0; i < 10; ++i) {
      RigidTransform g = RigidTransform::Identity();
      g.linear() = Eigen::AngleAxisd(kPi - delta, random.UnitVector()).toRotationMatrix();
      g.translation() = random.Vector(1.0);
      EXPECT_LT(PoseError(ExpSE3(LogSE3(g)), g), 1e-9) << "pi - " << delta;
    }
  }
  // A pure translation.
  RigidTransform t = RigidTransform::Identity();
  t.translation() = Vec3(0.3, -2.0, 1.0);
  Vec6 expected;
  expected << 0.3, -2.0, 1.0, 0.0, 0.0, 0.0;
  EXPECT_LT((LogSE3(t) - expected).norm(), 1e-15);
}

// Eq. 1.16: for a unit w, exp(xi^ theta) = [e^{w^ theta}, (I - e^{w^ theta})(w x v) + w w^T v
// theta]. A revolute joint about the axis through q: v = -w x q (pitch 0), and with pitch h: + h w.
TEST(Se3, ExpTwistOfARevoluteTwistIsTheScrewFormula) {
  Random random(7);
  for (int i = 0; i < 30; ++i) {
    const Vec3 w = random.UnitVector(), q = random.Vector(1.0);
    const double h = (i % 3 == 0) ? random.Uniform(-0.5, 0.5) : 0.0;
    Vec6 xi;
    xi << -w.cross(q) + h * w, w;
    for (double theta : {-2.0, -1e-6, 0.0, 0.4, 3.0}) {
      const Mat3 R = Eigen::AngleAxisd(theta, w).toRotationMatrix();
      const Vec3 v = xi.head<3>();
      const Vec3 p = (Mat3::Identity() - R) * w.cross(v) + w * w.dot(v) * theta;
      const RigidTransform g = ExpTwist(xi, theta);
      EXPECT_LT((g.linear() - R).cwiseAbs().maxCoeff(), 1e-14);
      EXPECT_LT((g.translation() - p).norm(), 1e-14);
      // The same as a rotation about the line through q plus a slide h theta along it.
      EXPECT_LT((g.translation() - ((Mat3::Identity() - R) * q + h * theta * w)).norm(), 1e-14);
      if (h == 0.0) {  // points on the axis stay put
        const Vec3 on_axis = q + 0.7 * w;
        EXPECT_LT((g * on_axis - on_axis).norm(), 1e-14);
      }
    }
  }
}

// Eq. 1.17: a prismatic twist (v, 0) with |v| = 1 gives [I, v theta].
TEST(Se3, ExpTwistOfAPrismaticTwistIsATranslation) {
  Random random(8);
  for (int i = 0; i < 10; ++i) {
    const Vec3 v = random.UnitVector();
    Vec6 xi;
    xi << v, Vec3::Zero();
    for (double theta : {-1.5, 0.0, 0.25, 4.0}) {
      const RigidTransform g = ExpTwist(xi, theta);
      EXPECT_EQ(g.linear(), Mat3::Identity());
      EXPECT_LT((g.translation() - v * theta).norm(), 1e-15);
    }
  }
}

TEST(Se3, AdjointOfAProductIsTheProductOfAdjoints) {
  Random random(9);
  for (int i = 0; i < 30; ++i) {
    const RigidTransform g1 = random.Pose(2.0), g2 = random.Pose(2.0);
    EXPECT_LT((Adjoint(g1 * g2) - Adjoint(g1) * Adjoint(g2)).cwiseAbs().maxCoeff(), 1e-13);
  }
  EXPECT_EQ(Adjoint(RigidTransform::Identity()), Mat6::Identity());
}

TEST(Se3, AdjointInverseIsTheInverseOfTheAdjoint) {
  Random random(10);
  for (int i = 0; i < 30; ++i) {
    const RigidTransform g = random.Pose(2.0);
    const Mat6 ad_inv = AdjointInverse(g);
    EXPECT_LT((ad_inv - Adjoint(g).inverse()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((ad_inv - Adjoint(g.inverse())).cwiseAbs().maxCoeff(), 1e-13);
    EXPECT_LT((ad_inv * Adjoint(g) - Mat6::Identity()).cwiseAbs().maxCoeff(), 1e-13);
  }
}

// (Ad_g xi)^ = g xi^ g^-1 (eq. 1.19 as matrices): Ad_g maps B-coordinates to A-coordinates.
TEST(Se3, AdjointActsOnTwistsByConjugation) {
  Random random(11);
  for (int i = 0; i < 30; ++i) {
    const RigidTransform g = random.Pose(2.0);
    const Vec6 xi = random.Twist(1.0, 1.0);
    const Mat4 conjugated = g.matrix() * HatTwist(xi) * g.inverse().matrix();
    EXPECT_LT((HatTwist(Adjoint(g) * xi) - conjugated).cwiseAbs().maxCoeff(), 1e-13);
    // And so exp(Ad_g xi) = g exp(xi) g^-1.
    EXPECT_LT(PoseError(ExpSE3(Adjoint(g) * xi), g * ExpSE3(xi) * g.inverse()), 1e-12);
  }
}

TEST(Se3, LieBracketIsTheMatrixCommutator) {
  Random random(12);
  for (int i = 0; i < 30; ++i) {
    const Vec6 a = random.Twist(1.0, 1.0), b = random.Twist(1.0, 1.0);
    const Mat4 commutator = HatTwist(a) * HatTwist(b) - HatTwist(b) * HatTwist(a);
    EXPECT_LT((commutator.row(3)).norm(), 1e-15);
    EXPECT_LT((LieBracket(a, b) - VeeTwist(commutator)).norm(), 1e-14);
    EXPECT_LT((LieBracketMatrix(a) * b - LieBracket(a, b)).norm(), 1e-15);
    EXPECT_LT((LieBracket(a, b) + LieBracket(b, a)).norm(), 1e-15);
    EXPECT_LT(LieBracket(a, a).norm(), 1e-15);
    // Ad_g is a Lie algebra automorphism.
    const RigidTransform g = random.Pose(1.0);
    EXPECT_LT((Adjoint(g) * LieBracket(a, b) - LieBracket(Adjoint(g) * a, Adjoint(g) * b)).norm(),
              1e-13);
  }
}

TEST(Se3, LieBracketSatisfiesTheJacobiIdentity) {
  Random random(13);
  for (int i = 0; i < 30; ++i) {
    const Vec6 a = random.Twist(1.0, 1.0), b = random.Twist(1.0, 1.0), c = random.Twist(1.0, 1.0);
    const Vec6 jacobi = LieBracket(a, LieBracket(b, c)) + LieBracket(b, LieBracket(c, a)) +
                        LieBracket(c, LieBracket(a, b));
    EXPECT_LT(jacobi.norm(), 1e-14);
  }
}

}  // namespace
}  // namespace biomorph
