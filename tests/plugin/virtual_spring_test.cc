// The virtual-spring law (eqs. 2.13-2.22): sign, selection, potential, options.
#include "plugin/physics/virtual_spring.h"

#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"

namespace biomorph {
namespace {

RigidTransform RandomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RigidTransform X = RigidTransform::Identity();
  X.linear() = ExpSO3(Vec3(u(rng), u(rng), u(rng)) * 2.0);
  X.translation() = Vec3(u(rng), u(rng), u(rng)) * 0.05;
  return X;
}

// C_o displaced from its ideal pose X_W_Cf * R_psi by a translation t and rotation vector r,
// both given in C_f components.
RigidTransform DisplacedCo(const RigidTransform& X_W_Cf, double psi, const Vec3& t_Cf,
                           const Vec3& r_Cf) {
  RigidTransform X = RigidTransform::Identity();
  const Mat3 R_Cf = X_W_Cf.linear();
  X.linear() = ExpSO3(R_Cf * r_Cf) * R_Cf * PsiRotation(psi);
  X.translation() = X_W_Cf.translation() + R_Cf * t_Cf;
  return X;
}

VirtualSpringParameters Stiff(ContactType type = ContactType::kRolling) {
  VirtualSpringParameters p;
  p.type = type;
  p.mu_t = 1e4;
  p.mu_r = 0.5;
  return p;
}

TEST(VirtualSpring, MaskSelectsTheConstrainedComponents) {
  VirtualSpringParameters p;
  EXPECT_EQ(ConstraintCount(ContactType::kRolling), 4);
  EXPECT_EQ(ConstraintCount(ContactType::kHinge), 5);
  EXPECT_EQ(ConstraintMask(p).sum(), 4.0);
  EXPECT_EQ(ConstraintMask(p)(3), 0.0);
  EXPECT_EQ(ConstraintMask(p)(4), 0.0);
  EXPECT_EQ(ConstraintMask(p)(5), 1.0);
  p.type = ContactType::kHinge;
  p.hinge_axis = 1;  // rolling about y: the rotation about x is blocked
  EXPECT_EQ(ConstraintMask(p)(3), 1.0);
  EXPECT_EQ(ConstraintMask(p)(4), 0.0);
  p.hinge_axis = 0;
  EXPECT_EQ(ConstraintMask(p)(3), 0.0);
  EXPECT_EQ(ConstraintMask(p)(4), 1.0);
}

// A point contact (hard finger, c = 3) holds the translations only: for any pose, psi and
// relative velocity its moment is zero in all three components, and its force is the rolling
// contact's translational force (the two laws share the translations), energy without the spin
// term: 1/2 mu_t |dx_p|^2 - f^_p . dx_p.
TEST(VirtualSpring, APointContactHasNoMomentAndTheRollingContactsForce) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VirtualSpringParameters rolling = Stiff(ContactType::kRolling);
  rolling.d_t = 3.0;
  rolling.d_r = 0.01;
  rolling.preload << 0.1, -0.2, 1.5, 0.0, 0.0, 0.03;
  VirtualSpringParameters point = rolling;
  point.type = ContactType::kPoint;
  EXPECT_EQ(ConstraintCount(ContactType::kPoint), 3);
  EXPECT_EQ(ConstraintMask(point), (Vec6() << 1, 1, 1, 0, 0, 0).finished());
  for (int i = 0; i < 50; ++i) {
    const RigidTransform X_W_Cf = RandomPose(rng);
    const double psi = 3.0 * u(rng);
    const Vec3 t = 1e-3 * Vec3(u(rng), u(rng), u(rng));
    const Vec3 r = 0.5 * Vec3(u(rng), u(rng), u(rng));  // up to ~0.9 rad, spin included
    const Vec6 dv = (Vec6() << u(rng), u(rng), u(rng), 10 * u(rng), 10 * u(rng), 10 * u(rng)).finished();
    const RigidTransform X_W_Co = DisplacedCo(X_W_Cf, psi, t, r);
    const VirtualSpringResult a = EvaluateVirtualSpring(point, X_W_Cf, X_W_Co, psi, dv);
    const VirtualSpringResult b = EvaluateVirtualSpring(rolling, X_W_Cf, X_W_Co, psi, dv);
    EXPECT_EQ(a.force.tail<3>(), Vec3::Zero());
    EXPECT_EQ(a.moment_O_W, Vec3::Zero());
    EXPECT_NE(b.force(5), 0.0) << "the rolling contact's spin spring acts here";
    EXPECT_EQ(a.force.head<3>(), b.force.head<3>());
    EXPECT_EQ(a.force_O_W, b.force_O_W);
    const Vec3 dx = a.deflection.head<3>();
    EXPECT_NEAR(a.energy, 0.5 * point.mu_t * dx.squaredNorm() - point.preload.head<3>().dot(dx), 1e-15);
  }
}

TEST(VirtualSpring, IdealPoseHasNoDeflection) {
  std::mt19937 rng(1);
  for (int i = 0; i < 50; ++i) {
    const RigidTransform X_W_Cf = RandomPose(rng);
    const double psi = std::uniform_real_distribution<double>(-3.0, 3.0)(rng);
    const RigidTransform X_W_Co = DisplacedCo(X_W_Cf, psi, Vec3::Zero(), Vec3::Zero());
    EXPECT_LT(ContactDeflection(X_W_Cf, X_W_Co, psi).norm(), 1e-12);
    // The deflection recovers a known displacement exactly (finite SE(3) error).
    const Vec3 t(0.001, -0.002, 0.0005), r(0.1, -0.05, 0.2);
    const Vec6 dx = ContactDeflection(X_W_Cf, DisplacedCo(X_W_Cf, psi, t, r), psi);
    EXPECT_LT((dx.head<3>() - t).norm(), 1e-12);
    EXPECT_LT((dx.tail<3>() - r).norm(), 1e-12);
  }
}

TEST(VirtualSpring, ForceOnOOpposesItsDisplacement) {
  std::mt19937 rng(2);
  const VirtualSpringParameters p = Stiff();
  for (int i = 0; i < 20; ++i) {
    const RigidTransform X_W_Cf = RandomPose(rng);
    const double psi = 0.7;
    for (int axis = 0; axis < 3; ++axis) {
      Vec3 t = Vec3::Zero();
      t(axis) = 1e-4;
      const VirtualSpringResult r = EvaluateVirtualSpring(
          p, X_W_Cf, DisplacedCo(X_W_Cf, psi, t, Vec3::Zero()), psi, Vec6::Zero());
      EXPECT_NEAR(r.force(axis), -p.mu_t * 1e-4, 1e-9);
      // In world terms: the force on O points against O's displacement.
      const Vec3 displacement_W = X_W_Cf.linear() * t;
      EXPECT_LT(r.force_O_W.dot(displacement_W), 0.0);
      EXPECT_NEAR(r.force_O_W.norm(), p.mu_t * 1e-4, 1e-9);
    }
    // Pressing O into F (negative normal deflection) gives a positive (compressive) p_n.
    const VirtualSpringResult pressed = EvaluateVirtualSpring(
        p, X_W_Cf, DisplacedCo(X_W_Cf, psi, Vec3(0, 0, -2e-5), Vec3::Zero()), psi, Vec6::Zero());
    EXPECT_NEAR(pressed.force(2), 0.2, 1e-9);
    // Spin of O about the normal: restoring spin moment.
    const VirtualSpringResult spun = EvaluateVirtualSpring(
        p, X_W_Cf, DisplacedCo(X_W_Cf, psi, Vec3::Zero(), Vec3(0, 0, 0.01)), psi, Vec6::Zero());
    EXPECT_NEAR(spun.force(5), -p.mu_r * 0.01, 1e-12);
    EXPECT_LT(spun.moment_O_W.dot(X_W_Cf.linear().col(2)), 0.0);
  }
}

TEST(VirtualSpring, RollingRotationsAreFreeAndTheHingeBlocksOne) {
  const RigidTransform X_W_Cf = RigidTransform::Identity();
  const double psi = M_PI;
  const RigidTransform tilted = DisplacedCo(X_W_Cf, psi, Vec3::Zero(), Vec3(0.02, 0.03, 0.0));
  const VirtualSpringResult rolling = EvaluateVirtualSpring(Stiff(), X_W_Cf, tilted, psi, Vec6::Zero());
  EXPECT_LT(rolling.force.norm(), 1e-12);
  EXPECT_LT(rolling.energy, 1e-15);
  VirtualSpringParameters hinge = Stiff(ContactType::kHinge);
  hinge.hinge_axis = 1;
  const VirtualSpringResult h = EvaluateVirtualSpring(hinge, X_W_Cf, tilted, psi, Vec6::Zero());
  EXPECT_NEAR(h.force(3), -hinge.mu_r * 0.02, 1e-12);  // blocked tilt
  EXPECT_EQ(h.force(4), 0.0);                            // free rolling about y
}

TEST(VirtualSpring, ElasticForceIsMinusTheGradientOfThePotential) {
  // Translations: exact (isotropic stiffness, midpoint application); moments: to first order in
  // the rotation error. (A translational preload applied at the midpoint rather than at the two
  // anchors is off the gradient by the couple dx/2 x f^; the moments are checked without it.)
  std::mt19937 rng(3);
  VirtualSpringParameters p = Stiff(ContactType::kHinge);
  p.preload << 0.1, -0.2, 0.5, 0.01, 0.0, -0.02;
  VirtualSpringParameters p_rot = p;
  p_rot.preload.head<3>().setZero();
  for (int i = 0; i < 20; ++i) {
    const RigidTransform X_W_Cf = RandomPose(rng);
    const double psi = -1.1;
    const RigidTransform X_W_Co =
        DisplacedCo(X_W_Cf, psi, Vec3(2e-5, -1e-5, -3e-5), Vec3(2e-4, -1e-4, 3e-4));
    const VirtualSpringResult r = EvaluateVirtualSpring(p, X_W_Cf, X_W_Co, psi, Vec6::Zero());
    const VirtualSpringResult r_rot =
        EvaluateVirtualSpring(p_rot, X_W_Cf, X_W_Co, psi, Vec6::Zero());
    const double h = 1e-7;
    for (int k = 0; k < 3; ++k) {
      // Translate the whole body O by h along world axis k.
      RigidTransform plus = X_W_Co, minus = X_W_Co;
      plus.translation()(k) += h;
      minus.translation()(k) -= h;
      const double dV = (EvaluateVirtualSpring(p, X_W_Cf, plus, psi, Vec6::Zero()).energy -
                         EvaluateVirtualSpring(p, X_W_Cf, minus, psi, Vec6::Zero()).energy) /
                        (2 * h);
      EXPECT_NEAR(r.force_O_W(k), -dV, 1e-6 * (1.0 + std::abs(dV)));
      // Rotate O by h about world axis k through the application point.
      const Mat3 dR = ExpSO3(Vec3::Unit(k) * h);
      auto rotated = [&](const Mat3& R) {
        RigidTransform X = X_W_Co;
        X.linear() = R * X_W_Co.linear();
        X.translation() = r_rot.point_W + R * (X_W_Co.translation() - r_rot.point_W);
        return X;
      };
      const double dV_rot =
          (EvaluateVirtualSpring(p_rot, X_W_Cf, rotated(dR), psi, Vec6::Zero()).energy -
           EvaluateVirtualSpring(p_rot, X_W_Cf, rotated(dR.transpose()), psi, Vec6::Zero())
               .energy) /
          (2 * h);
      EXPECT_NEAR(r_rot.moment_O_W(k), -dV_rot, 1e-3 * r_rot.moment_O_W.norm() + 1e-9);
    }
  }
}

TEST(VirtualSpring, PotentialDecreasesAlongTheForce) {
  std::mt19937 rng(4);
  const VirtualSpringParameters p = Stiff();
  for (int i = 0; i < 20; ++i) {
    const RigidTransform X_W_Cf = RandomPose(rng);
    const double psi = 0.3;
    const RigidTransform X_W_Co =
        DisplacedCo(X_W_Cf, psi, Vec3(1e-4, 3e-5, -2e-5), Vec3(0.0, 0.0, 0.02));
    const VirtualSpringResult r = EvaluateVirtualSpring(p, X_W_Cf, X_W_Co, psi, Vec6::Zero());
    RigidTransform moved = X_W_Co;
    moved.translation() += 1e-9 * r.force_O_W;
    moved.linear() = ExpSO3(1e-6 * r.moment_O_W) * moved.linear();
    EXPECT_LT(EvaluateVirtualSpring(p, X_W_Cf, moved, psi, Vec6::Zero()).energy, r.energy);
  }
}

TEST(VirtualSpring, DampingOpposesTheRelativeVelocity) {
  VirtualSpringParameters p = Stiff();
  p.d_t = 3.0;
  p.d_r = 0.01;
  Vec6 v;
  v << 0.1, -0.2, 0.05, 1.0, 2.0, -3.0;
  const RigidTransform I = RigidTransform::Identity();
  const VirtualSpringResult r =
      EvaluateVirtualSpring(p, I, DisplacedCo(I, 0.0, Vec3::Zero(), Vec3::Zero()), 0.0, v);
  EXPECT_NEAR(r.force(0), -0.3, 1e-12);
  EXPECT_NEAR(r.force(1), 0.6, 1e-12);
  EXPECT_NEAR(r.force(2), -0.15, 1e-12);
  EXPECT_EQ(r.force(3), 0.0);  // rolling velocity is free
  EXPECT_EQ(r.force(4), 0.0);
  EXPECT_NEAR(r.force(5), 0.03, 1e-12);
}

TEST(VirtualSpring, PreloadActsAtZeroDeflection) {
  VirtualSpringParameters p = Stiff();
  p.preload << 0.0, 0.0, 2.0, 0.0, 0.0, 0.0;
  const RigidTransform I = RigidTransform::Identity();
  const VirtualSpringResult r =
      EvaluateVirtualSpring(p, I, DisplacedCo(I, 0.0, Vec3::Zero(), Vec3::Zero()), 0.0, Vec6::Zero());
  EXPECT_DOUBLE_EQ(r.force(2), 2.0);  // compression
  EXPECT_GT(r.force_O_W.z(), 0.0);    // pushes O away from F along f's normal
  // Equilibrium of the preloaded spring: p_n = 0 at dx_z = preload / mu_t.
  const VirtualSpringResult open = EvaluateVirtualSpring(
      p, I, DisplacedCo(I, 0.0, Vec3(0, 0, 2.0 / p.mu_t), Vec3::Zero()), 0.0, Vec6::Zero());
  EXPECT_NEAR(open.force(2), 0.0, 1e-12);
}

TEST(VirtualSpring, UnilateralSeparates) {
  VirtualSpringParameters p = Stiff();
  p.unilateral = true;
  const RigidTransform I = RigidTransform::Identity();
  const VirtualSpringResult apart = EvaluateVirtualSpring(
      p, I, DisplacedCo(I, 0.0, Vec3(1e-4, 0, 1e-5), Vec3(0, 0, 0.1)), 0.0, Vec6::Zero());
  EXPECT_TRUE(apart.separated);
  EXPECT_EQ(apart.force.norm(), 0.0);
  EXPECT_EQ(apart.force_O_W.norm(), 0.0);
  EXPECT_EQ(apart.energy, 0.0);
  // In compression the unilateral spring equals the bilateral one.
  const RigidTransform pressed = DisplacedCo(I, 0.0, Vec3(1e-5, 0, -1e-5), Vec3(0, 0, 0.01));
  VirtualSpringParameters bilateral = p;
  bilateral.unilateral = false;
  const VirtualSpringResult a = EvaluateVirtualSpring(p, I, pressed, 0.0, Vec6::Zero());
  const VirtualSpringResult b = EvaluateVirtualSpring(bilateral, I, pressed, 0.0, Vec6::Zero());
  EXPECT_FALSE(a.separated);
  EXPECT_EQ((a.force - b.force).norm(), 0.0);
}

TEST(VirtualSpring, SlipPutsTheTangentialForceOnTheConeBoundary) {
  VirtualSpringParameters p = Stiff();
  p.slip = true;
  p.friction = 0.5;
  const RigidTransform I = RigidTransform::Identity();
  // p_n = 1e4 * 1e-4 = 1 N; tangential trial = 1e4 * (3e-4, 4e-4) = (3, 4) N > 0.5 N.
  const VirtualSpringResult r = EvaluateVirtualSpring(
      p, I, DisplacedCo(I, 0.0, Vec3(3e-4, 4e-4, -1e-4), Vec3::Zero()), 0.0, Vec6::Zero());
  EXPECT_TRUE(r.slipping);
  EXPECT_NEAR(r.force(2), 1.0, 1e-12);
  EXPECT_NEAR(r.force.head<2>().norm(), 0.5, 1e-12);
  EXPECT_NEAR(r.force(0) / r.force(1), 0.75, 1e-12);
  EXPECT_LT(r.force(0), 0.0);
  // After the anchor's move, the elastic tangential force is exactly the boundary force.
  EXPECT_LT((-p.mu_t * r.deflection.head<2>() - r.force.head<2>()).norm(), 1e-12);
  EXPECT_LT((r.slip_displacement - (r.deflection.head<2>() - Vec2(3e-4, 4e-4))).norm(), 1e-15);
  // Inside the cone nothing slips.
  const VirtualSpringResult stick = EvaluateVirtualSpring(
      p, I, DisplacedCo(I, 0.0, Vec3(1e-5, 0, -1e-4), Vec3::Zero()), 0.0, Vec6::Zero());
  EXPECT_FALSE(stick.slipping);
  EXPECT_NEAR(stick.force(0), -0.1, 1e-12);
}

TEST(VirtualSpring, WrenchesAreAppliedAtTheMidpoint) {
  const RigidTransform I = RigidTransform::Identity();
  const RigidTransform X_W_Co = DisplacedCo(I, 0.0, Vec3(2e-4, -4e-4, 6e-4), Vec3::Zero());
  const VirtualSpringResult r = EvaluateVirtualSpring(Stiff(), I, X_W_Co, 0.0, Vec6::Zero());
  EXPECT_LT((r.point_W - Vec3(1e-4, -2e-4, 3e-4)).norm(), 1e-15);
}

}  // namespace
}  // namespace biomorph
