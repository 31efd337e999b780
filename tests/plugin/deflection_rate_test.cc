// The contact deflection's rate (physics/virtual_spring.h ContactDeflectionRate) and the Gauss
// frame's motion along a surface (kinematics/contact_kinematics.h GaussFrameMotion), which
// backward_euler's constant takes (plugin/README.md "Integration"), against central differences.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/physics/virtual_spring.h"
#include "plugin/surfaces/surfaces.h"

namespace biomorph {
namespace {

Vec3 RandomVec3(std::mt19937* rng, double scale) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return scale * Vec3(u(*rng), u(*rng), u(*rng));
}

// X moved for a time t at the world angular velocity w with its origin at velocity v.
RigidTransform Moved(const RigidTransform& X, const Vec3& w, const Vec3& v, double t) {
  RigidTransform Y = X;
  Y.linear() = ExpSO3(t * w) * X.linear();
  Y.translation() = X.translation() + t * v;
  return Y;
}

TEST(ContactDeflectionRate, IsTheDeflectionsDerivativeAlongTheFramesMotion) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  // Deflections from round-off size to a finite one (0.4 rad, 4 mm): the rotation's rate needs
  // Log's Jacobian there.
  for (double size : {1e-9, 1e-4, 1e-2, 0.4}) {
    for (int trial = 0; trial < 20; ++trial) {
      RigidTransform X_W_Cf = RigidTransform::Identity();
      X_W_Cf.linear() = ExpSO3(RandomVec3(&rng, 3.0));
      X_W_Cf.translation() = RandomVec3(&rng, 0.1);
      const double psi = 3.0 * u(rng);
      // C_o near its ideal pose C_f R_psi, off by `size`.
      RigidTransform X_W_Co = RigidTransform::Identity();
      X_W_Co.linear() = ExpSO3(RandomVec3(&rng, size)) * X_W_Cf.linear() * PsiRotation(psi);
      X_W_Co.translation() = X_W_Cf.translation() + RandomVec3(&rng, 0.01 * size);
      const Vec3 w_f = RandomVec3(&rng, 5.0), v_f = RandomVec3(&rng, 0.3), w_o = RandomVec3(&rng, 5.0),
                 v_o = RandomVec3(&rng, 0.3);
      const double psi_dot = 5.0 * u(rng);
      const Vec6 deflection = ContactDeflection(X_W_Cf, X_W_Co, psi);
      const Vec6 rate = ContactDeflectionRate(X_W_Cf, X_W_Co, psi, deflection, w_f, v_f, w_o, v_o, psi_dot);
      const double t = 1e-5;
      auto at = [&](double s) {
        return ContactDeflection(Moved(X_W_Cf, w_f, v_f, s), Moved(X_W_Co, w_o, v_o, s), psi + s * psi_dot);
      };
      const Vec6 difference = (at(t) - at(-t)) / (2.0 * t);
      // The difference's truncation, t^2 / 6 of the third derivative (~5^3): ~1e-8.
      EXPECT_LT((rate - difference).lpNorm<Eigen::Infinity>(), 1e-7)
          << "size " << size << " trial " << trial << "\n" << rate.transpose() << "\n" << difference.transpose();
    }
  }
}

TEST(GaussFrameMotion, IsTheFramesDerivativeAlongTheSurface) {
  const std::vector<std::pair<std::string, std::vector<double>>> surfaces = {
      {"sphere", {0.02}}, {"saddle", {0.03, 12.0, 0.1}}, {"ellipsoid", {0.02, 0.03}}, {"cylinder", {0.02, 0.1}}};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (const auto& [kind, params] : surfaces) {
    const std::unique_ptr<Surface> surface = MakeSurface(kind, params);
    const ChartDomain domain = surface->Domain();
    for (int trial = 0; trial < 20; ++trial) {
      Vec2 alpha;
      for (int i = 0; i < 2; ++i) {
        const double lo = std::isfinite(domain.lower(i)) ? domain.lower(i) : -0.05;
        const double hi = std::isfinite(domain.upper(i)) ? domain.upper(i) : 0.05;
        alpha(i) = lo + (hi - lo) * (0.25 + 0.25 * (u(rng) + 1.0));  // the middle half of the domain
      }
      const Vec2 alpha_dot(u(rng), u(rng));
      const SurfaceGeometry g = surface->Geometry(alpha);
      Vec3 velocity, angular_velocity;
      GaussFrameMotion(g, alpha_dot, &velocity, &angular_velocity);
      const double t = 1e-6;
      const SurfaceGeometry plus = surface->Geometry(alpha + t * alpha_dot), minus = surface->Geometry(alpha - t * alpha_dot);
      // In the frame's axes: the point's velocity G^T c', the frame's angular velocity vee(G^T G').
      const Vec3 point_rate = g.gauss_frame.transpose() * (plus.point - minus.point) / (2.0 * t);
      const Mat3 turn = g.gauss_frame.transpose() * (plus.gauss_frame - minus.gauss_frame) / (2.0 * t);
      const Vec3 turn_rate = Vee(0.5 * (turn - turn.transpose()));
      const double scale = 1.0 + velocity.norm() + angular_velocity.norm();
      EXPECT_LT((velocity - point_rate).norm(), 1e-6 * scale) << kind << " trial " << trial;
      EXPECT_LT((angular_velocity - turn_rate).norm(), 1e-6 * scale)
          << kind << " trial " << trial << ": " << angular_velocity.transpose() << " vs " << turn_rate.transpose();
    }
  }
}

}  // namespace
}  // namespace biomorph
