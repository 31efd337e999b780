// RelativeTwist against a finite difference of X_Lo_Lf = X_W_Lo^-1 X_W_Lf, and the properties of
// the surfaces' geometric parameters that Montana's equations rely on.
#include <cmath>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/surfaces/surfaces.h"

namespace biomorph::test {
namespace {

// A frame moving as X(t) = Exp(t a) X0 Exp(t b): at t = 0 its spatial twist is a + Ad_X0 b.
struct MovingFrame {
  RigidTransform X0;
  Vec6 a, b;
  RigidTransform At(double t) const { return ExpSE3(t * a) * X0 * ExpSE3(t * b); }
  // World angular velocity and velocity of the material point at the frame origin, at t = 0.
  void WorldVelocity(Vec3* v_W, Vec3* w_W) const {
    const Vec6 spatial = a + Adjoint(X0) * b;
    *w_W = spatial.tail<3>();
    *v_W = spatial.head<3>() + spatial.tail<3>().cross(X0.translation());
  }
};

RigidTransform Pose(const Vec3& rotation, const Vec3& translation) {
  RigidTransform X = RigidTransform::Identity();
  X.linear() = ExpSO3(rotation);
  X.translation() = translation;
  return X;
}

TEST(RelativeTwist, MatchesFiniteDifferenceOfRelativePose) {
  std::vector<std::pair<MovingFrame, MovingFrame>> pairs;
  Vec6 a1, b1, a2, b2;
  a1 << 0.3, -0.2, 0.5, 0.7, -1.1, 0.4;
  b1 << -0.1, 0.4, 0.2, 0.3, 0.2, -0.9;
  a2 << 0.2, 0.1, -0.3, -0.5, 0.6, 0.8;
  b2 << 0.05, -0.3, 0.1, 1.2, 0.1, 0.3;
  pairs.push_back({{Pose(Vec3(0.2, -0.4, 1.0), Vec3(0.1, 0.3, -0.2)), a1, b1},
                   {Pose(Vec3(-0.7, 0.3, 0.2), Vec3(-0.4, 0.1, 0.5)), a2, b2}});
  pairs.push_back({{Pose(Vec3(1.5, 0.2, -0.3), Vec3(1.0, -2.0, 0.5)), a2, Vec6::Zero()},
                   {Pose(Vec3(0.0, 0.0, 0.0), Vec3(0.0, 0.0, 0.0)), Vec6::Zero(), a1}});
  for (const auto& [f, o] : pairs) {
    Vec3 v_F, w_F, v_O, w_O;
    f.WorldVelocity(&v_F, &w_F);
    o.WorldVelocity(&v_O, &w_O);
    const Vec6 V = RelativeTwist(f.X0, v_F, w_F, o.X0, v_O, w_O);

    auto relative = [&](double t) { return (o.At(t).inverse() * f.At(t)).matrix(); };
    const double h = 1e-5;
    const Mat4 X_Lo_Lf = relative(0.0);
    const Mat4 derivative = (relative(h) - relative(-h)) / (2.0 * h);
    const Mat4 body = X_Lo_Lf.inverse() * derivative;  // = V^ (body twist in L_f)
    const Vec6 V_fd = VeeTwist(body);
    EXPECT_LT((V - V_fd).norm(), 1e-8 * (1.0 + V.norm())) << V.transpose() << "\n"
                                                          << V_fd.transpose();
    // The finite-difference matrix is a twist: its rotation block is skew.
    EXPECT_LT((body.topLeftCorner<3, 3>() + body.topLeftCorner<3, 3>().transpose()).norm(), 1e-8);
  }
}

TEST(RelativeTwist, FramesOnOneRigidBodyHaveNoRelativeMotion) {
  const RigidTransform X_W_B = Pose(Vec3(0.3, 0.1, -0.6), Vec3(0.2, 0.0, 0.1));
  const Vec3 w_W(0.4, -0.9, 0.2), v_B_W(0.1, 0.3, -0.2);  // origin of B
  const RigidTransform X_W_Lf = X_W_B * Pose(Vec3(1.0, 0.0, 0.2), Vec3(0.05, -0.02, 0.03));
  const RigidTransform X_W_Lo = X_W_B * Pose(Vec3(-0.3, 0.5, 0.0), Vec3(-0.04, 0.01, 0.0));
  auto point_velocity = [&](const Vec3& p_W) {
    return Vec3(v_B_W + w_W.cross(p_W - X_W_B.translation()));
  };
  const Vec6 V = RelativeTwist(X_W_Lf, point_velocity(X_W_Lf.translation()), w_W, X_W_Lo,
                               point_velocity(X_W_Lo.translation()), w_W);
  EXPECT_LT(V.norm(), 1e-15);
}

// Montana's equations (see contact_kinematics.h) use: the tangential part of the normal's
// derivative is K M alpha' ([x y]^T n' = K M alpha'), and T M alpha' = y . x' (x turning toward
// y). Checked by central differences of the Gauss frame along random chart directions.
TEST(SurfaceGeometryContract, CurvatureAndTorsionAreTheFrameDerivatives) {
  std::vector<std::unique_ptr<Surface>> surfaces;
  surfaces.push_back(std::make_unique<Sphere>(0.05));
  surfaces.push_back(std::make_unique<Ellipsoid>(0.05, 0.03));
  surfaces.push_back(std::make_unique<Ellipsoid>(0.02, 0.06));
  surfaces.push_back(std::make_unique<Saddle>(0.01, 10.0, 0.02));
  surfaces.push_back(std::make_unique<Cylinder>(0.02));
  surfaces.push_back(std::make_unique<Plane>());
  const std::vector<Vec2> points = {Vec2(0.3, 0.004), Vec2(-1.2, -0.006), Vec2(2.0, 0.0)};
  const std::vector<Vec2> directions = {Vec2(1.0, 0.0), Vec2(0.0, 1.0), Vec2(0.6, -0.8)};
  for (const auto& surface : surfaces) {
    for (Vec2 alpha : points) {
      if (surface->Kind() == "sphere" || surface->Kind() == "ellipsoid") alpha.y() *= 100.0;
      const SurfaceGeometry g = surface->Geometry(alpha);
      for (const Vec2& d : directions) {
        const double eps = 1e-6;
        const Mat3 dG = (surface->Geometry(alpha + eps * d).gauss_frame -
                         surface->Geometry(alpha - eps * d).gauss_frame) /
                        (2.0 * eps);
        const Vec3 x = g.gauss_frame.col(0), y = g.gauss_frame.col(1);
        const Vec2 speed = g.metric * d;  // M alpha'
        const double scale = 1.0 + g.curvature.norm() * speed.norm();
        const Vec2 dn_tangential(x.dot(dG.col(2)), y.dot(dG.col(2)));
        EXPECT_LT((dn_tangential - g.curvature * speed).norm(), 1e-6 * scale)
            << surface->Kind() << " at " << alpha.transpose();
        EXPECT_NEAR(y.dot(dG.col(0)), g.torsion.dot(speed), 1e-6 * scale)
            << surface->Kind() << " at " << alpha.transpose();
      }
    }
  }
}

}  // namespace
}  // namespace biomorph::test
