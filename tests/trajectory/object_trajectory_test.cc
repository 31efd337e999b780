// The minimum-jerk move (controller/trajectory/object_trajectory.h): analytic velocities
// and accelerations against central finite differences of the pose, the minimum-jerk profile's
// closed-form values, rest at both ends, and input validation.
#include "controller/trajectory/object_trajectory.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "plugin/geometry/se3.h"

namespace biomorph {
namespace {

RigidTransform InitialPose() {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = Eigen::AngleAxisd(0.7, Vec3(0.2, -0.5, 0.8).normalized()).toRotationMatrix();
  X.translation() = Vec3(0.1, -0.05, 0.2);
  return X;
}

ObjectTrajectoryParameters Parameters() {
  ObjectTrajectoryParameters p;
  p.start = 0.3;
  p.duration = 1.7;
  p.translation_W = Vec3(0.02, -0.01, 0.03);
  p.axis_B = Vec3(1.0, 2.0, -0.5);  // not unit: the constructor normalises
  p.angle = 0.9;
  return p;
}

TEST(MinimumJerkMoveTest, DerivativesMatchFiniteDifferences) {
  const MinimumJerkMove trajectory(InitialPose(), Parameters());
  const double h = 1e-5;
  for (double t = 0.35; t < 1.95; t += 0.1) {
    const ObjectReference r = trajectory.Evaluate(t);
    const ObjectReference rp = trajectory.Evaluate(t + h), rm = trajectory.Evaluate(t - h);
    const Vec3 v_fd = (rp.X_WO.translation() - rm.X_WO.translation()) / (2 * h);
    const Vec3 a_fd = (rp.v_W - rm.v_W) / (2 * h);
    const Vec3 a_fd2 = (rp.X_WO.translation() - 2 * r.X_WO.translation() + rm.X_WO.translation()) / (h * h);
    // Body angular velocity: R^T R' = w_B^ (MuJoCo's free-joint convention).
    const Vec3 w_fd = Vee(r.X_WO.linear().transpose() * (rp.X_WO.linear() - rm.X_WO.linear()) / (2 * h));
    const Vec3 dw_fd = (rp.w_B - rm.w_B) / (2 * h);
    EXPECT_LT((r.v_W - v_fd).norm(), 1e-8) << "t = " << t;
    EXPECT_LT((r.a_W - a_fd).norm(), 1e-7) << "t = " << t;
    EXPECT_LT((r.a_W - a_fd2).norm(), 1e-4) << "t = " << t;
    EXPECT_LT((r.w_B - w_fd).norm(), 1e-8) << "t = " << t;
    EXPECT_LT((r.dw_B - dw_fd).norm(), 1e-7) << "t = " << t;
    // A proper rotation.
    EXPECT_LT((r.X_WO.linear().transpose() * r.X_WO.linear() - Mat3::Identity()).norm(), 1e-12);
  }
}

TEST(MinimumJerkMoveTest, RestToRestAndEndPoses) {
  const ObjectTrajectoryParameters p = Parameters();
  const RigidTransform X0 = InitialPose();
  const MinimumJerkMove trajectory(X0, p);
  for (double t : {-1.0, 0.0, p.start}) {
    const ObjectReference r = trajectory.Evaluate(t);
    EXPECT_LT((r.X_WO.matrix() - X0.matrix()).norm(), 1e-15);
    EXPECT_EQ(r.v_W.norm() + r.w_B.norm() + r.a_W.norm() + r.dw_B.norm(), 0.0);
  }
  const Vec3 axis = p.axis_B.normalized();
  const Mat3 R_end = X0.linear() * Eigen::AngleAxisd(p.angle, axis).toRotationMatrix();
  for (double t : {p.start + p.duration, p.start + p.duration + 5.0}) {
    const ObjectReference r = trajectory.Evaluate(t);
    EXPECT_LT((r.X_WO.translation() - (X0.translation() + p.translation_W)).norm(), 1e-14);
    EXPECT_LT((r.X_WO.linear() - R_end).norm(), 1e-12);
    EXPECT_EQ(r.v_W.norm() + r.w_B.norm() + r.a_W.norm() + r.dw_B.norm(), 0.0);
  }
  // Continuity into the rest phases: velocity O(eps^2), acceleration O(eps) just inside.
  const double eps = 1e-4;
  for (double t : {p.start + eps, p.start + p.duration - eps}) {
    const ObjectReference r = trajectory.Evaluate(t);
    EXPECT_LT(r.v_W.norm(), 1e-6);
    EXPECT_LT(r.a_W.norm(), 1e-3);
    EXPECT_LT(r.dw_B.norm(), 1e-2);
  }
  // The rotation is about a fixed axis: R(t) axis_B is the same world axis throughout, and the
  // angular velocity is along it.
  for (double t = 0.4; t < 2.0; t += 0.3) {
    const ObjectReference r = trajectory.Evaluate(t);
    EXPECT_LT((r.X_WO.linear() * axis - X0.linear() * axis).norm(), 1e-12);
    EXPECT_LT(r.w_B.cross(axis).norm(), 1e-12);
  }
}

TEST(MinimumJerkMoveTest, MinimumJerkClosedForm) {
  const ObjectTrajectoryParameters p = Parameters();
  const MinimumJerkMove trajectory(InitialPose(), p);
  const double T = p.duration;
  const auto mid = trajectory.ProgressAt(p.start + 0.5 * T);
  EXPECT_NEAR(mid.s, 0.5, 1e-15);
  EXPECT_NEAR(mid.ds, 1.875 / T, 1e-13);  // peak speed 15/8 of the mean
  EXPECT_NEAR(mid.dds, 0.0, 1e-12);
  // Peak acceleration 10 sqrt(3) / 3 / T^2 at tau = (3 - sqrt 3) / 6.
  const double tau = (3.0 - std::sqrt(3.0)) / 6.0;
  EXPECT_NEAR(trajectory.ProgressAt(p.start + tau * T).dds, 10.0 * std::sqrt(3.0) / 3.0 / (T * T), 1e-12);
  // Monotone progress.
  double previous = -1.0;
  for (double t = 0.0; t < 2.5; t += 0.01) {
    const double s = trajectory.ProgressAt(t).s;
    EXPECT_GE(s, previous);
    EXPECT_GE(s, 0.0);
    EXPECT_LE(s, 1.0);
    previous = s;
  }
}

TEST(MinimumJerkMoveTest, InvalidParametersThrow) {
  ObjectTrajectoryParameters p = Parameters();
  p.duration = 0.0;
  EXPECT_THROW(MinimumJerkMove(InitialPose(), p), std::invalid_argument);
  p = Parameters();
  p.axis_B = Vec3::Zero();
  EXPECT_THROW(MinimumJerkMove(InitialPose(), p), std::invalid_argument);
  p.angle = 0.0;  // a pure translation may leave the axis out
  EXPECT_NO_THROW(MinimumJerkMove(InitialPose(), p));
}

}  // namespace
}  // namespace biomorph
