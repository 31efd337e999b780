// Montana's equations against closed forms: a sphere rolling on a plane, pure sliding, and the
// statuses for singular / indefinite relative curvature and bad input.
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/surfaces/surfaces.h"
#include "tests/kinematics/contact_motion_harness.h"

namespace biomorph::test {
namespace {

constexpr double kPi = 3.141592653589793238462643383279502884;

Vec6 Rolling(double w_x, double w_y) {
  Vec6 V = Vec6::Zero();
  V(3) = w_x;
  V(4) = w_y;
  return V;
}

bool AllZero(const ContactCoordinateRates& r) {
  return r.alpha_f_dot.isZero(0.0) && r.alpha_o_dot.isZero(0.0) && r.psi_dot == 0.0;
}

// ---- (1) a sphere rolling on a plane ------------------------------------------------------

TEST(SphereOnPlane, ContactSpeedOnBothSurfacesIsRadiusTimesRollingRate) {
  const double R = 0.05;
  const Sphere sphere(R);
  const Plane plane;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    ContactCoordinates eta;
    eta.alpha_f = Vec2(kPi * uni(rng), 1.2 * uni(rng));
    eta.alpha_o = Vec2(uni(rng), uni(rng));
    eta.psi = kPi * uni(rng);
    const Vec6 V = Rolling(2.0 * uni(rng), 2.0 * uni(rng));
    ContactCoordinateRates rates;
    ASSERT_EQ(MontanaRates(sphere, plane, eta, V, MontanaOptions{}, &rates),
              ContactKinematicsStatus::kOk);
    const double expected = R * V.tail<3>().norm();
    const Mat2 M_f = sphere.Geometry(eta.alpha_f).metric;
    const Mat2 M_o = plane.Geometry(eta.alpha_o).metric;
    EXPECT_NEAR((M_f * rates.alpha_f_dot).norm(), expected, 1e-12);
    EXPECT_NEAR((M_o * rates.alpha_o_dot).norm(), expected, 1e-12);
    // The plane's contact point moves perpendicular to the rolling axis (w x n direction).
    const Vec2 w_t = V.segment<2>(3);
    const Vec2 speed_f = M_f * rates.alpha_f_dot;
    EXPECT_NEAR(speed_f.dot(w_t), 0.0, 1e-12);
  }
}

// Rolling along the equator (w_y) and along a meridian (w_x): both are geodesics of the
// sphere along which the chart's x axis is parallel, so psi stays constant, the sphere's
// coordinate advances by the rolling angle and the plane's contact point moves on a straight
// line by R times the angle.
TEST(SphereOnPlane, StraightRollsKeepPsiConstantAndTravelRTimesAngle) {
  const double R = 0.05;
  const Sphere sphere(R);
  const Plane plane;
  for (int axis = 0; axis < 2; ++axis) {
    ContactMotionCase mc;
    mc.surface_f = &sphere;
    mc.surface_o = &plane;
    mc.eta0.alpha_f = axis == 0 ? Vec2(0.3, -0.4) : Vec2(0.3, 0.0);
    mc.eta0.alpha_o = Vec2(0.01, 0.02);
    mc.eta0.psi = 0.7;
    mc.length_scale = R;
    mc.duration = 1.0;
    // angle(t) = t + 0.25 (1 - cos 2t) about x_f (axis 0) or y_f (axis 1).
    mc.relative_twist = [axis](double t) {
      const double rate = 1.0 + 0.5 * std::sin(2.0 * t);
      return axis == 0 ? Rolling(rate, 0.0) : Rolling(0.0, rate);
    };
    const double angle = 1.0 + 0.25 * (1.0 - std::cos(2.0));
    for (bool o_moves : {false, true}) {
      if (o_moves) mc.twist_O << 0.01, 0.02, -0.01, -0.2, 0.1, 0.3;
      const ContactMotionResult r = Simulate(mc, Integrator::kRk4, 200);
      ASSERT_TRUE(r.ok) << ToString(r.first_failure);
      EXPECT_LT(r.max_violation, 1e-9);
      const ContactCoordinates& eta = r.final_state.eta;
      EXPECT_NEAR(eta.psi, mc.eta0.psi, 1e-12) << "axis " << axis;
      // M_f alpha_f' = R [-w_y, w_x]: a meridian roll (w_x) raises v; an equator roll lowers u.
      if (axis == 0) {
        EXPECT_NEAR(eta.alpha_f.y() - mc.eta0.alpha_f.y(), angle, 1e-9);
        EXPECT_NEAR(eta.alpha_f.x(), mc.eta0.alpha_f.x(), 1e-12);
      } else {
        EXPECT_NEAR(eta.alpha_f.x() - mc.eta0.alpha_f.x(), -angle, 1e-9);
        EXPECT_NEAR(eta.alpha_f.y(), 0.0, 1e-12);
      }
      // Straight line on the plane: M_o alpha_o' = R_psi M_f alpha_f'.
      const Vec2 direction_f = axis == 0 ? Vec2(0.0, 1.0) : Vec2(-1.0, 0.0);
      const Vec2 expected_o = mc.eta0.alpha_o + R * angle * (PsiRotation2(mc.eta0.psi) * direction_f);
      EXPECT_LT((eta.alpha_o - expected_o).norm(), 1e-10);
    }
  }
}

// ---- (3) pure sliding ---------------------------------------------------------------------

Vec6 Sliding(double v_x, double v_y) {
  Vec6 V = Vec6::Zero();
  V(0) = v_x;
  V(1) = v_y;
  return V;
}

// A plane (F) sliding under a sphere (O): the sphere's contact point stays, the plane's moves
// by the sliding distance (opposite to the plane's motion relative to the sphere).
TEST(PureSliding, PlaneUnderSphereMovesOnlyThePlanesCoordinates) {
  const double R = 0.04;
  const Plane plane;
  const Sphere sphere(R);
  ContactMotionCase mc;
  mc.surface_f = &plane;
  mc.surface_o = &sphere;
  mc.eta0.alpha_f = Vec2(0.01, -0.02);
  mc.eta0.alpha_o = Vec2(0.5, 0.3);
  mc.eta0.psi = 2.2;
  mc.options.motion = ContactMotion::kSliding;
  mc.length_scale = R;
  mc.duration = 1.0;
  mc.relative_twist = [](double t) { return Sliding(0.03 * std::cos(t), 0.02 + 0.01 * t); };
  // Sliding displacement in L_f axes: integral of (v_x, v_y).
  const Vec2 displacement(0.03 * std::sin(1.0), 0.02 + 0.005);
  for (bool o_moves : {false, true}) {
    if (o_moves) mc.twist_O << 0.01, 0.02, -0.01, -0.2, 0.1, 0.3;
    const ContactMotionResult r = Simulate(mc, Integrator::kRk4, 100);
    ASSERT_TRUE(r.ok) << ToString(r.first_failure);
    EXPECT_LT(r.max_violation, 1e-10);
    const ContactCoordinates& eta = r.final_state.eta;
    EXPECT_LT((eta.alpha_o - mc.eta0.alpha_o).norm(), 1e-14);
    EXPECT_NEAR(eta.psi, mc.eta0.psi, 1e-14);
    EXPECT_LT((eta.alpha_f - (mc.eta0.alpha_f - displacement)).norm(), 1e-12);
  }
}

// A sphere (F) sliding over a plane (O): the sphere's coordinates stay, the plane's move by
// the sliding distance, turned into C_o's axes by R_psi.
TEST(PureSliding, SphereOverPlaneMovesOnlyThePlanesCoordinates) {
  const Sphere sphere(0.05);
  const Plane plane;
  ContactCoordinates eta;
  eta.alpha_f = Vec2(0.4, -0.3);
  eta.alpha_o = Vec2(0.2, 0.1);
  eta.psi = -0.9;
  MontanaOptions options;
  options.motion = ContactMotion::kSliding;
  const Vec2 v(0.3, -0.2);
  ContactCoordinateRates rates;
  ASSERT_EQ(MontanaRates(sphere, plane, eta, Sliding(v.x(), v.y()), options, &rates),
            ContactKinematicsStatus::kOk);
  EXPECT_LT(rates.alpha_f_dot.norm(), 1e-15);
  EXPECT_LT((rates.alpha_o_dot - PsiRotation2(eta.psi) * v).norm(), 1e-14);
  EXPECT_EQ(rates.psi_dot, 0.0);
  // Rolling mode ignores v entirely.
  options.motion = ContactMotion::kRolling;
  ASSERT_EQ(MontanaRates(sphere, plane, eta, Sliding(v.x(), v.y()), options, &rates),
            ContactKinematicsStatus::kOk);
  EXPECT_TRUE(AllZero(rates));
}

// Spin about the normal only moves psi, at the spin rate, in kSliding; kRolling ignores it.
TEST(PureSliding, SpinChangesOnlyPsi) {
  const Ellipsoid ellipsoid(0.05, 0.03);
  const Sphere sphere(0.04);
  ContactCoordinates eta;
  eta.alpha_f = Vec2(0.4, -0.3);
  eta.alpha_o = Vec2(0.2, 0.1);
  eta.psi = 0.3;
  Vec6 V = Vec6::Zero();
  V(5) = 0.8;
  MontanaOptions options;
  options.motion = ContactMotion::kSliding;
  ContactCoordinateRates rates;
  ASSERT_EQ(MontanaRates(ellipsoid, sphere, eta, V, options, &rates), ContactKinematicsStatus::kOk);
  EXPECT_EQ(rates.alpha_f_dot, Vec2::Zero());
  EXPECT_EQ(rates.alpha_o_dot, Vec2::Zero());
  EXPECT_DOUBLE_EQ(rates.psi_dot, 0.8);
}

// A point contact (kRollingSpin) is the rolling form with the spin kept: its points move as
// kRolling's and its psi' is kRolling's plus w_z, the same as eq. 1.45 (kSliding) with v = 0;
// v itself is ignored. Pure spin about the normal (sphere on plane, sphere on sphere) moves psi
// at exactly the spin rate and leaves the points where they are.
TEST(PointContact, RollingSpinIsRollingPlusTheSpinRate) {
  const Ellipsoid ellipsoid(0.05, 0.03);
  const Sphere sphere(0.04);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    ContactCoordinates eta;
    eta.alpha_f = Vec2(kPi * uni(rng), 1.2 * uni(rng));
    eta.alpha_o = Vec2(kPi * uni(rng), 1.2 * uni(rng));
    eta.psi = kPi * uni(rng);
    Vec6 V;
    V << uni(rng), uni(rng), uni(rng), 2 * uni(rng), 2 * uni(rng), 5 * uni(rng);
    Vec6 V_no_v = V;
    V_no_v.head<3>().setZero();
    ContactCoordinateRates spin, rolling, sliding;
    MontanaOptions options;
    options.motion = ContactMotion::kRollingSpin;
    ASSERT_EQ(MontanaRates(ellipsoid, sphere, eta, V, options, &spin), ContactKinematicsStatus::kOk);
    options.motion = ContactMotion::kRolling;
    ASSERT_EQ(MontanaRates(ellipsoid, sphere, eta, V, options, &rolling), ContactKinematicsStatus::kOk);
    options.motion = ContactMotion::kSliding;
    ASSERT_EQ(MontanaRates(ellipsoid, sphere, eta, V_no_v, options, &sliding), ContactKinematicsStatus::kOk);
    EXPECT_EQ(spin.alpha_f_dot, rolling.alpha_f_dot);
    EXPECT_EQ(spin.alpha_o_dot, rolling.alpha_o_dot);
    EXPECT_NEAR(spin.psi_dot, rolling.psi_dot + V(5), 1e-12);
    EXPECT_LT((spin.alpha_f_dot - sliding.alpha_f_dot).norm(), 1e-12);
    EXPECT_LT((spin.alpha_o_dot - sliding.alpha_o_dot).norm(), 1e-12);
    EXPECT_NEAR(spin.psi_dot, sliding.psi_dot, 1e-12);
  }
  const Plane plane;
  for (double w_n : {-7.0, 0.5, 30.0}) {
    Vec6 V = Vec6::Zero();
    V(5) = w_n;
    ContactCoordinates eta;
    eta.alpha_f = Vec2(0.3, 0.2);
    eta.psi = 1.0;
    MontanaOptions options;
    options.motion = ContactMotion::kRollingSpin;
    for (const Surface* o : {static_cast<const Surface*>(&plane), static_cast<const Surface*>(&sphere)}) {
      ContactCoordinateRates rates;
      ASSERT_EQ(MontanaRates(sphere, *o, eta, V, options, &rates), ContactKinematicsStatus::kOk);
      EXPECT_EQ(rates.alpha_f_dot, Vec2::Zero());
      EXPECT_EQ(rates.alpha_o_dot, Vec2::Zero());
      EXPECT_EQ(rates.psi_dot, w_n);
    }
  }
}

// ---- (4) statuses --------------------------------------------------------------------------

void ExpectStatus(const Surface& f, const Surface& o, const ContactCoordinates& eta,
                  ContactMotion motion, ContactKinematicsStatus expected) {
  MontanaOptions options;
  options.motion = motion;
  ContactCoordinateRates rates;
  rates.alpha_f_dot = Vec2(1.0, 1.0);  // must be reset to zero
  rates.psi_dot = 1.0;
  Vec6 V;
  V << 0.1, 0.2, 0.0, 0.7, -0.4, 0.3;
  EXPECT_EQ(MontanaRates(f, o, eta, V, options, &rates), expected)
      << f.Kind() << "/" << o.Kind() << " motion " << static_cast<int>(motion);
  EXPECT_TRUE(AllZero(rates));
  EXPECT_TRUE(rates.alpha_f_dot.allFinite() && rates.alpha_o_dot.allFinite() &&
              std::isfinite(rates.psi_dot));
  EXPECT_NE(std::string(ToString(expected)), "");
}

TEST(Statuses, PlaneOnPlaneIsSingularInEveryForm) {
  const Plane plane;
  const ContactCoordinates eta;
  for (ContactMotion m :
       {ContactMotion::kSliding, ContactMotion::kRolling, ContactMotion::kRolling1Dof}) {
    ExpectStatus(plane, plane, eta, m, ContactKinematicsStatus::kSingularRelativeCurvature);
  }
}

TEST(Statuses, ParallelCylindersAreSingularIn2DofAndFineIn1Dof) {
  const Cylinder f(0.02), o(0.03);
  ContactCoordinates eta;
  eta.alpha_f = Vec2(0.3, 0.01);
  eta.alpha_o = Vec2(-0.2, 0.0);
  for (double psi : {0.0, kPi}) {
    eta.psi = psi;
    ExpectStatus(f, o, eta, ContactMotion::kRolling,
                 ContactKinematicsStatus::kSingularRelativeCurvature);
    ExpectStatus(f, o, eta, ContactMotion::kSliding,
                 ContactKinematicsStatus::kSingularRelativeCurvature);
    MontanaOptions options;
    options.motion = ContactMotion::kRolling1Dof;
    ContactCoordinateRates rates;
    ASSERT_EQ(MontanaRates(f, o, eta, Rolling(0.5, 0.8), options, &rates),
              ContactKinematicsStatus::kOk);
    // Only the curved (u) direction evolves; w_x (about the curved direction) is dropped.
    // Speed of the contact on f: |w_y| / (1/R_f + 1/R_o).
    const double speed = 0.8 / (1.0 / 0.02 + 1.0 / 0.03);
    EXPECT_NEAR(rates.alpha_f_dot.x() * 0.02, -speed, 1e-13);
    EXPECT_NEAR(rates.alpha_f_dot.y(), 0.0, 1e-13);
    EXPECT_NEAR(std::abs(rates.alpha_o_dot.x()) * 0.03, speed, 1e-13);
    EXPECT_NEAR(rates.alpha_o_dot.y(), 0.0, 1e-13);
    EXPECT_NEAR(rates.psi_dot, 0.0, 1e-13);
  }
  // Crossed cylinders are a regular 2-DoF contact.
  eta.psi = 0.5 * kPi;
  MontanaOptions options;
  ContactCoordinateRates rates;
  EXPECT_EQ(MontanaRates(f, o, eta, Rolling(0.5, 0.8), options, &rates),
            ContactKinematicsStatus::kOk);
}

// A hinge with slightly misaligned axes (psi = delta) stays a hinge in the 1-DoF form: the rates
// are continuous in delta and the coordinate along the axis barely moves, while the 2-DoF form
// gives the crossed-cylinder solution whose contact rushes along the axes (~ 1/delta).
TEST(Statuses, MisalignedHingeStaysAHinge) {
  const Cylinder f(0.02), o(0.03);
  ContactCoordinates eta;
  eta.alpha_f = Vec2(0.3, 0.01);
  eta.alpha_o = Vec2(-0.2, 0.0);
  MontanaOptions hinge;
  hinge.motion = ContactMotion::kRolling1Dof;
  ContactCoordinateRates aligned, misaligned, free_rolling;
  ASSERT_EQ(MontanaRates(f, o, eta, Rolling(0.0, 0.8), hinge, &aligned),
            ContactKinematicsStatus::kOk);
  const double delta = 0.02;
  eta.psi = delta;
  ASSERT_EQ(MontanaRates(f, o, eta, Rolling(0.0, 0.8), hinge, &misaligned),
            ContactKinematicsStatus::kOk);
  EXPECT_NEAR(misaligned.alpha_f_dot.x(), aligned.alpha_f_dot.x(),
              5.0 * delta * delta * std::abs(aligned.alpha_f_dot.x()));
  EXPECT_LT(std::abs(misaligned.alpha_f_dot.y()),
            2.0 * delta * std::abs(aligned.alpha_f_dot.x()) * 0.02);
  ASSERT_EQ(MontanaRates(f, o, eta, Rolling(0.0, 0.8), MontanaOptions{}, &free_rolling),
            ContactKinematicsStatus::kOk);
  EXPECT_GT(std::abs(free_rolling.alpha_f_dot.y()),
            0.1 / delta * std::abs(aligned.alpha_f_dot.x()) * 0.02);
}

TEST(Statuses, UncrossedSaddlesAreIndefinite) {
  const Saddle saddle(0.01, 10.0, 0.02);
  ContactCoordinates eta;
  eta.alpha_f = Vec2(0.1, 0.0);
  eta.alpha_o = Vec2(-0.3, 0.0);
  for (double psi : {0.0, kPi, 0.2}) {
    eta.psi = psi;
    for (ContactMotion m :
         {ContactMotion::kSliding, ContactMotion::kRolling, ContactMotion::kRolling1Dof}) {
      ExpectStatus(saddle, saddle, eta, m, ContactKinematicsStatus::kIndefiniteRelativeCurvature);
    }
  }
  // Crossed, the same pair is positive definite.
  eta.psi = 0.5 * kPi;
  ContactCoordinateRates rates;
  EXPECT_EQ(MontanaRates(saddle, saddle, eta, Rolling(0.5, 0.8), MontanaOptions{}, &rates),
            ContactKinematicsStatus::kOk);
}

// A large sphere (K = 10 /m) on the saddle's concave direction (-20 /m): too strong a
// concavity for the convex partner.
TEST(Statuses, ConvexOnTooConcaveIsIndefinite) {
  const Saddle saddle(0.01, 10.0, 0.02);
  const Sphere big(0.1), small(0.02);
  ContactCoordinates eta;
  eta.alpha_f = Vec2(0.3, 0.1);
  eta.alpha_o = Vec2(0.0, 0.0);
  eta.psi = 0.4;
  ExpectStatus(big, saddle, eta, ContactMotion::kRolling,
               ContactKinematicsStatus::kIndefiniteRelativeCurvature);
  // A small sphere (K = 50 /m) fits the concavity.
  ContactCoordinateRates rates;
  EXPECT_EQ(MontanaRates(small, saddle, eta, Rolling(0.5, 0.8), MontanaOptions{}, &rates),
            ContactKinematicsStatus::kOk);
}

TEST(Statuses, ChartPoleAndNonFiniteInput) {
  const Sphere sphere(0.05);
  const Plane plane;
  ContactCoordinates eta;
  eta.alpha_f = Vec2(0.0, 0.5 * kPi);  // the pole: |c_u| = 0
  ExpectStatus(sphere, plane, eta, ContactMotion::kRolling,
               ContactKinematicsStatus::kSingularChart);
  eta.alpha_f = Vec2(0.0, std::numeric_limits<double>::quiet_NaN());
  ExpectStatus(sphere, plane, eta, ContactMotion::kRolling,
               ContactKinematicsStatus::kNonFiniteInput);
  eta.alpha_f = Vec2::Zero();
  eta.psi = std::numeric_limits<double>::infinity();
  ExpectStatus(sphere, plane, eta, ContactMotion::kRolling,
               ContactKinematicsStatus::kNonFiniteInput);
  eta.psi = 0.0;
  Vec6 V = Rolling(std::numeric_limits<double>::quiet_NaN(), 0.0);
  ContactCoordinateRates rates;
  EXPECT_EQ(MontanaRates(sphere, plane, eta, V, MontanaOptions{}, &rates),
            ContactKinematicsStatus::kNonFiniteInput);
  EXPECT_TRUE(AllZero(rates));
  // Geometry overload with a degenerate metric.
  SurfaceGeometry g_f = sphere.Geometry(Vec2::Zero());
  const SurfaceGeometry g_o = plane.Geometry(Vec2::Zero());
  g_f.metric(0, 0) = 0.0;
  EXPECT_EQ(MontanaRates(g_f, g_o, 0.0, Rolling(0.1, 0.2), MontanaOptions{}, &rates),
            ContactKinematicsStatus::kSingularChart);
  EXPECT_TRUE(AllZero(rates));
}

// ---- R_psi ---------------------------------------------------------------------------------

TEST(PsiRotation, IsASymmetricInvolutionFlippingTheNormal) {
  for (double psi : {-2.5, -0.3, 0.0, 0.7, 3.0}) {
    const Mat3 R = PsiRotation(psi);
    EXPECT_LT((R * R - Mat3::Identity()).norm(), 1e-15);
    EXPECT_EQ((R - R.transpose()).norm(), 0.0);
    EXPECT_NEAR(R.determinant(), 1.0, 1e-15);  // a rotation (by pi about a tangent axis)
    EXPECT_EQ(R(2, 2), -1.0);
    EXPECT_EQ((R.topLeftCorner<2, 2>() - PsiRotation2(psi)).norm(), 0.0);
    EXPECT_NEAR(PsiFromRotation(R), std::remainder(psi, 2.0 * kPi), 1e-14);
    // Column 0 is x_o in C_f axes (R_Cf_Co) and x_f in C_o axes (R_Co_Cf): x_o is x_f turned by
    // psi about -n_f = -z, and x_f is x_o turned by -psi about +n_o = +z. Same vector.
    EXPECT_LT((R.col(0) - ExpSO3(Vec3(0.0, 0.0, -psi)) * Vec3::UnitX()).norm(), 1e-15);
  }
}

}  // namespace
}  // namespace biomorph::test
