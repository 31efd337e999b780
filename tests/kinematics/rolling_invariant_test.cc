// The invariant test that settles Montana's sign and frame conventions (contact_kinematics.h):
// drive two bodies through a prescribed relative motion at the contact, integrate the poses
// together with the contact coordinates, and check that c_f(alpha_f) and c_o(alpha_o) stay
// coincident in the world, the normals opposite and the tangent frames related by R_psi, with
// an error that converges at the integrator's order (RK4 ~ 4, Euler ~ 1).
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <memory>
#include <sstream>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "plugin/kinematics/contact_kinematics.h"
#include "plugin/surfaces/surfaces.h"
#include "tests/kinematics/contact_motion_harness.h"

namespace biomorph::test {
namespace {

constexpr double kPi = 3.141592653589793238462643383279502884;

enum class Drive { kRolling, kRolling1Dof, kSliding, kRollingSpin };

struct InvariantCase {
  std::string name;
  std::shared_ptr<Surface> f, o;
  ContactCoordinates eta0;
  double rate_scale = 1.0;    // rad/s of the rolling rates
  double length_scale = 1.0;  // m; the sliding speeds are 0.3 length_scale / s
  Drive drive = Drive::kRolling;
  bool o_moves = false;
  double min_psi_change = 0.0;  // asserts torsion was exercised
  bool may_spin = true;         // also run with spin (a point contact); false where a turn of psi
                                // would make the relative curvature indefinite
};

// gtest prints a parameter in test listings (and so in ctest's names): the case's name, not bytes.
void PrintTo(const InvariantCase& c, std::ostream* os) { *os << c.name; }

ContactMotionCase MakeCase(const InvariantCase& c) {
  ContactMotionCase mc;
  mc.surface_f = c.f.get();
  mc.surface_o = c.o.get();
  mc.eta0 = c.eta0;
  mc.length_scale = c.length_scale;
  mc.duration = 1.0;
  RigidTransform X_W_So0 = RigidTransform::Identity();
  X_W_So0.linear() = ExpSO3(Vec3(0.3, -0.5, 0.8));
  X_W_So0.translation() = Vec3(0.1, -0.2, 0.05);
  mc.X_W_So0 = X_W_So0;
  if (c.o_moves) {
    mc.twist_O << 0.02, -0.01, 0.015, 0.3, -0.2, 0.5;
  }
  const double s = c.rate_scale, sv = 0.3 * c.length_scale;
  switch (c.drive) {
    case Drive::kRolling:
      mc.options.motion = ContactMotion::kRolling;
      // Varying rolling rates about both tangent axes; v = 0, w_z = 0 (pure rolling).
      mc.relative_twist = [s](double t) {
        Vec6 V = Vec6::Zero();
        V(3) = s * (0.6 + 0.4 * std::sin(3.0 * t));
        V(4) = s * (0.2 - 0.5 * std::cos(2.0 * t));
        return V;
      };
      break;
    case Drive::kRolling1Dof:
      mc.options.motion = ContactMotion::kRolling1Dof;
      // Rolling about the hinge axis y_f only.
      mc.relative_twist = [s](double t) {
        Vec6 V = Vec6::Zero();
        V(4) = s * (0.6 + 0.4 * std::sin(3.0 * t));
        return V;
      };
      break;
    case Drive::kRollingSpin:
      mc.options.motion = ContactMotion::kRollingSpin;
      // A point contact: rolling about both tangent axes and spinning about the normal, v = 0;
      // psi must follow the spin for the frames to stay related by R_psi.
      mc.relative_twist = [s](double t) {
        Vec6 V = Vec6::Zero();
        V(3) = s * (0.6 + 0.4 * std::sin(3.0 * t));
        V(4) = s * (0.2 - 0.5 * std::cos(2.0 * t));
        V(5) = s * (2.0 + 1.5 * std::cos(t));
        return V;
      };
      break;
    case Drive::kSliding:
      mc.options.motion = ContactMotion::kSliding;
      // Everything but v_z: sliding, rolling and spinning together (eq. 1.45).
      mc.relative_twist = [s, sv](double t) {
        Vec6 V = Vec6::Zero();
        V(0) = sv * (0.5 + 0.5 * std::cos(2.5 * t));
        V(1) = sv * (-0.4 + 0.3 * std::sin(1.5 * t));
        V(3) = s * (0.6 + 0.4 * std::sin(3.0 * t));
        V(4) = s * (0.2 - 0.5 * std::cos(2.0 * t));
        V(5) = s * (0.7 * std::cos(t));
        return V;
      };
      break;
  }
  return mc;
}

std::vector<InvariantCase> Cases() {
  auto sphere = [](double r) { return std::make_shared<Sphere>(r); };
  auto plane = [] { return std::make_shared<Plane>(); };
  auto ellipsoid = [] { return std::make_shared<Ellipsoid>(0.05, 0.03); };
  auto saddle = [] { return std::make_shared<Saddle>(0.01, 10.0, 0.02); };
  auto cylinder = [](double r) { return std::make_shared<Cylinder>(r); };
  std::vector<InvariantCase> base = {
      {"SpherePlane", sphere(0.05), plane(), Eta(0.3, -0.2, 0.01, -0.02, 0.4), 1.0, 0.05},
      {"SphereSphere", sphere(0.03), sphere(0.05), Eta(0.2, 0.25, -0.4, -0.3, -0.7), 1.0, 0.03},
      {"EllipsoidPlane", ellipsoid(), plane(), Eta(0.1, 0.3, 0.0, 0.0, 1.1), 1.0, 0.05},
      {"EllipsoidSphere", ellipsoid(), sphere(0.04), Eta(-0.3, -0.25, 0.5, 0.2, 2.0), 1.0, 0.04},
      // Two saddles crossed at 90 degrees: K_f + K~_o ~ diag(80, 80) /m.
      {"SaddleSaddleCrossed", saddle(), saddle(), Eta(0.1, 0.002, -0.2, -0.001, 0.5 * kPi), 0.4,
       0.01},
      // Parallel axes (psi = 0: y_o = -y_f): the 1-DoF rolling hinge.
      {"CylinderCylinder1Dof", cylinder(0.02), cylinder(0.03), Eta(0.2, 0.01, -0.1, -0.02, 0.0), 1.0,
       0.02},
      // A plane (F) rolling / sliding under a sphere (O).
      {"PlaneSphere", plane(), sphere(0.05), Eta(0.02, -0.01, 0.4, 0.3, -1.2), 1.0, 0.05},
  };
  base[5].drive = Drive::kRolling1Dof;
  base[4].may_spin = false;  // crossed saddles turned by ~1 rad leave the crossed, convex configuration
  base[2].min_psi_change = 0.01;
  base[3].min_psi_change = 0.01;

  std::vector<InvariantCase> cases;
  for (const InvariantCase& c : base) {
    for (bool o_moves : {false, true}) {
      InvariantCase rolling = c;
      rolling.o_moves = o_moves;
      rolling.name += o_moves ? "_OMoving" : "_OFixed";
      cases.push_back(rolling);
      if (c.drive == Drive::kRolling) {
        InvariantCase sliding = rolling;
        sliding.drive = Drive::kSliding;
        sliding.name += "_Sliding";
        sliding.min_psi_change = 0.0;
        cases.push_back(sliding);
        if (!c.may_spin) continue;
        InvariantCase spinning = rolling;
        spinning.drive = Drive::kRollingSpin;
        spinning.name += "_Spinning";
        spinning.min_psi_change = 1.0;  // the spin (about 2 rad over the run) moves psi
        cases.push_back(spinning);
      }
    }
  }
  return cases;
}

class RollingInvariantTest : public ::testing::TestWithParam<InvariantCase> {};

TEST_P(RollingInvariantTest, ContactConditionsHoldToIntegrationOrder) {
  const InvariantCase& c = GetParam();
  const ContactMotionCase mc = MakeCase(c);

  // The initial state is an ideal contact.
  const ContactMotionState s0 = InitialState(mc);
  EXPECT_LT(Violation(mc, s0).Total(), 1e-12);

  // The harness's F twist realizes the prescribed relative twist (agreement with RelativeTwist).
  {
    Vec6 twist_F;
    ContactCoordinateRates rates;
    ASSERT_EQ(Derivative(mc, 0.3, s0, &twist_F, &rates), ContactKinematicsStatus::kOk);
    const RigidTransform X_W_Lf = s0.X_W_Sf * GaussFrame(*mc.surface_f, s0.eta.alpha_f);
    const RigidTransform X_W_Lo = s0.X_W_So * GaussFrame(*mc.surface_o, s0.eta.alpha_o);
    // World velocities from body twists: w_W = R w_b; v of the material point at the origin of L.
    auto world = [](const RigidTransform& X_W_S, const Vec6& V_S, const RigidTransform& X_W_L,
                    Vec3* v_W, Vec3* w_W) {
      *w_W = X_W_S.linear() * V_S.tail<3>();
      const Vec3 p_S = X_W_S.inverse() * X_W_L.translation();
      *v_W = X_W_S.linear() * (V_S.head<3>() + V_S.tail<3>().cross(p_S));
    };
    Vec3 v_F, w_F, v_O, w_O;
    world(s0.X_W_Sf, twist_F, X_W_Lf, &v_F, &w_F);
    world(s0.X_W_So, mc.twist_O, X_W_Lo, &v_O, &w_O);
    const Vec6 V = RelativeTwist(X_W_Lf, v_F, w_F, X_W_Lo, v_O, w_O);
    EXPECT_LT((V - mc.relative_twist(0.3)).norm(), 1e-12) << V.transpose();
  }

  struct Run {
    Integrator integrator;
    std::vector<int> steps;
    double min_order;
  };
  const std::vector<Run> runs = {{Integrator::kRk4, {16, 32, 64, 128}, 3.5},
                                 {Integrator::kEuler, {200, 400, 800, 1600}, 0.8}};
  for (const Run& run : runs) {
    std::vector<double> errors;
    for (int n : run.steps) {
      const ContactMotionResult r = Simulate(mc, run.integrator, n);
      ASSERT_TRUE(r.ok) << c.name << ": " << ToString(r.first_failure);
      errors.push_back(r.max_violation);
      // The motion is not trivial: the contact travels on both surfaces.
      EXPECT_GT(r.contact_path_f, 0.1 * c.length_scale) << c.name;
      EXPECT_GT(r.contact_path_o, 0.1 * c.length_scale) << c.name;
      if (c.min_psi_change > 0.0) {
        EXPECT_GT(std::abs(r.final_state.eta.psi - c.eta0.psi), c.min_psi_change) << c.name;
      }
    }
    const char* label = run.integrator == Integrator::kRk4 ? "RK4" : "Euler";
    std::ostringstream table_stream;
    table_stream << std::scientific << std::setprecision(3);
    for (size_t i = 0; i < errors.size(); ++i) {
      table_stream << "  n=" << run.steps[i] << " err=" << errors[i];
    }
    const std::string table = table_stream.str();
    // Coarse errors well above round-off, so the measured order means something.
    EXPECT_GT(errors.front(), 1e-12) << c.name << " " << label << table;
    for (size_t i = 0; i + 1 < errors.size(); ++i) {
      const double order = std::log2(errors[i] / errors[i + 1]);
      EXPECT_GT(order, run.min_order) << c.name << " " << label << " n=" << run.steps[i] << table;
    }
    if (run.integrator == Integrator::kRk4) {
      EXPECT_LT(errors.back(), 1e-7) << c.name << table;
    } else {
      EXPECT_LT(errors.back(), 1e-2) << c.name << table;
    }
    RecordProperty(std::string(label) + "_errors", table);
  }
}

// The contact plugin's pose-driven scheme (AdvanceAlongScrew): the exact motion (the harness's RK4
// at 1024 steps, whose own contact violation is ~1e-11) sampled every 1024 / n steps; eta carried
// from sample to sample along the screw between the sampled relative poses X_So_Sf, then checked
// against each sampled pose by the contact conditions (an independent measure: the reference's
// own eta is not used). The midpoint rule over a screw chord is second order: the measured order
// between n and 2n is above 1.8 for every pair and drive, except the hinge, exact at every step.
TEST_P(RollingInvariantTest, AdvanceAlongScrewIsSecondOrderAlongSampledPoses) {
  const InvariantCase& c = GetParam();
  const ContactMotionCase mc = MakeCase(c);
  constexpr int kReferenceSteps = 1024;
  std::vector<ContactMotionState> reference;
  const ContactMotionResult exact = Simulate(mc, Integrator::kRk4, kReferenceSteps, &reference);
  ASSERT_TRUE(exact.ok) << c.name;
  ASSERT_EQ(reference.size(), static_cast<size_t>(kReferenceSteps + 1));
  const std::vector<int> steps = {16, 32, 64, 128};
  std::vector<double> errors;
  for (int n : steps) {
    const int stride = kReferenceSteps / n;
    ContactMotionState s = reference[0];
    double worst = 0.0;
    for (int i = 1; i <= n; ++i) {
      const ContactMotionState& before = reference[(i - 1) * stride];
      const ContactMotionState& after = reference[i * stride];
      const RigidTransform X_So_Sf0 = before.X_W_So.inverse() * before.X_W_Sf;
      const RigidTransform X_So_Sf1 = after.X_W_So.inverse() * after.X_W_Sf;
      const Vec6 xi = LogSE3(X_So_Sf0.inverse() * X_So_Sf1);
      ContactCoordinates advanced;
      ASSERT_EQ(AdvanceAlongScrew(*mc.surface_f, *mc.surface_o, s.eta, xi, mc.options, &advanced),
                ContactKinematicsStatus::kOk)
          << c.name << " n=" << n << " step " << i;
      s.X_W_Sf = after.X_W_Sf;
      s.X_W_So = after.X_W_So;
      s.eta = advanced;
      worst = std::max(worst, Violation(mc, s).Total());
    }
    errors.push_back(worst);
  }
  std::ostringstream table;
  table << std::scientific << std::setprecision(3);
  for (size_t i = 0; i < errors.size(); ++i) table << "  n=" << steps[i] << " err=" << errors[i];
  if (c.drive == Drive::kRolling1Dof) {
    // A hinge's advance is exact at any step: its rolling form takes the relative rotation alone,
    // about the fixed hinge axis, and the chord screw has the exact rotation angle (measured
    // 3.8e-14, round-off).
    for (double e : errors) EXPECT_LT(e, 1e-12) << c.name << table.str();
  } else {
    EXPECT_GT(errors.front(), 1e-9) << c.name << table.str();  // far above the reference's error
    for (size_t i = 0; i + 1 < errors.size(); ++i) {
      EXPECT_GT(std::log2(errors[i] / errors[i + 1]), 1.8) << c.name << " n=" << steps[i] << table.str();
    }
    // Measured at n = 128: 1.8e-7 (saddles) to 1.9e-4 (the spinning ellipsoid on a plane).
    EXPECT_LT(errors.back(), 3e-4) << c.name << table.str();
  }
  RecordProperty("screw_errors", table.str());
}

INSTANTIATE_TEST_SUITE_P(Pairs, RollingInvariantTest,
                         ::testing::ValuesIn(Cases()),
                         [](const ::testing::TestParamInfo<InvariantCase>& info) {
                           return info.param.name;
                         });

// Closed form: a ball of radius R rolling on a plane along its chart's equator by the angle theta
// in one step. The relative motion is one screw (the ball's centre moves by R theta while it
// turns by theta about the axis across the path), Montana's rates are constant along it, and the
// midpoint rule lands exactly: alpha_f moves by R theta along the plane, the ball's longitude by
// theta, psi not at all; for every angle up to a quarter turn.
TEST(AdvanceAlongScrew, ABallRolledAlongItsEquatorInOneStepLandsExactly) {
  const double R = 0.02;
  const Sphere ball(R);
  const Plane floor;
  MontanaOptions options;
  options.motion = ContactMotion::kRolling;
  for (double theta : {1e-3, 0.1, 0.7, 0.5 * kPi}) {
    // f = the plane (S_f = world floor frame, normal +z), o = the ball, whose surface frame sits at
    // its centre (0, 0, R) with the chart's equator through the lowest point: S_o turned so that
    // the chart point alpha_o = (0, 0) is at -z (x_So = -z_W, z_So = x_W, y_So = y_W x ... ).
    RigidTransform X_W_So = RigidTransform::Identity();
    Mat3 R_W_So;
    R_W_So.col(0) = Vec3(0, 0, -1);  // c(0, 0) = R x_So: the lowest point
    R_W_So.col(1) = Vec3(1, 0, 0);   // u grows toward +x_W at the lowest point
    R_W_So.col(2) = Vec3(0, -1, 0);
    X_W_So.linear() = R_W_So;
    X_W_So.translation() = Vec3(0, 0, R);
    ContactCoordinates eta;  // the plane's point (0, 0) under the ball's (0, 0)
    eta.alpha_f = Vec2::Zero();
    eta.alpha_o = Vec2::Zero();
    // psi from the frames: x_f = x_W; x_o at the lowest point is d c / du = R y_So = +x_W.
    const RigidTransform X_W_Cf = GaussFrame(floor, eta.alpha_f);
    const RigidTransform X_W_Co = X_W_So * GaussFrame(ball, eta.alpha_o);
    eta.psi = PsiFromRotation(X_W_Cf.linear().transpose() * X_W_Co.linear());
    ASSERT_LT((X_W_Cf.linear().transpose() * X_W_Co.linear() - PsiRotation(eta.psi)).norm(), 1e-15);
    // The ball rolls toward +x by theta: it turns by theta about +y_W, its centre moves R theta.
    // Relative to the ball, the floor (S_f = W) moves by the inverse.
    RigidTransform X_W_So1 = RigidTransform::Identity();
    X_W_So1.linear() = ExpSO3(Vec3(0, theta, 0)) * R_W_So;
    X_W_So1.translation() = Vec3(R * theta, 0, R);
    const RigidTransform X_So_Sf0 = X_W_So.inverse();
    const RigidTransform X_So_Sf1 = X_W_So1.inverse();
    const Vec6 xi = LogSE3(X_So_Sf0.inverse() * X_So_Sf1);
    ContactCoordinates advanced;
    ASSERT_EQ(AdvanceAlongScrew(floor, ball, eta, xi, options, &advanced), ContactKinematicsStatus::kOk);
    EXPECT_NEAR(advanced.alpha_f.x(), R * theta, 1e-15) << theta;
    EXPECT_NEAR(advanced.alpha_f.y(), 0.0, 1e-15) << theta;
    EXPECT_NEAR(advanced.alpha_o.x(), theta, 1e-14) << theta;
    EXPECT_NEAR(advanced.alpha_o.y(), 0.0, 1e-15) << theta;
    EXPECT_NEAR(advanced.psi, eta.psi, 1e-14) << theta;
    // And the advanced points are the new pose's contact point: the ball's lowest point.
    const Vec3 p_W = X_W_So1 * ball.Point(advanced.alpha_o);
    EXPECT_LT((p_W - Vec3(R * theta, 0, 0)).norm(), 1e-15) << theta;
  }
}

// The twist at the contact is the screw carried to the Gauss frame of f: the velocity of F's
// material point at c_f(alpha_f) and F's angular velocity, both in C_f (a direct computation).
TEST(AdvanceAlongScrew, TheTwistAtTheContactIsTheScrewCarriedToTheGaussFrame) {
  const Ellipsoid f(0.05, 0.03);
  const Vec2 alpha_f(0.4, -0.3);
  const SurfaceGeometry g = f.Geometry(alpha_f);
  const Vec6 xi = (Vec6() << 0.3, -0.1, 0.2, 0.7, -1.1, 0.4).finished();
  const Vec6 twist = TwistAtContact(g, xi);
  const Vec3 v_point_Sf = xi.head<3>() + xi.tail<3>().cross(g.point);  // rigid-body velocity field
  EXPECT_LT((twist.head<3>() - g.gauss_frame.transpose() * v_point_Sf).norm(), 1e-15);
  EXPECT_LT((twist.tail<3>() - g.gauss_frame.transpose() * xi.tail<3>()).norm(), 1e-15);
  // The same as the adjoint of the Gauss frame's inverse.
  EXPECT_LT((twist - AdjointInverse(GaussFrame(g)) * xi).norm(), 1e-14);
}

}  // namespace
}  // namespace biomorph::test
