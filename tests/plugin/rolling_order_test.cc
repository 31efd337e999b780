// The contact plugin's coordinates follow a rolling loop to second order in the time step, under
// every MuJoCo integrator (contact_plugin.h: the pose-driven advance). MuJoCo in the loop: body F
// (free, 1e6 kg, spherical inertia, no gravity, soft springs: the spring's pull moves it by less
// than 1e-12 m) is driven through the exact rolling motion of tests/kinematics' harness (its RK4
// at 4096 steps, contact violation ~1e-13), by setting before each step the qvel that carries
// MuJoCo's free joint from its present pose to the next sampled one. The rolling loop: the
// relative angular velocity turns once around the contact normal in 1 s,
//   w(t) = omega (cos 2 pi t, sin 2 pi t, 0) in C_f.
// After the loop the plugin's anchors are compared with the reference's: the contact-point drift
// (m, the larger of the two anchors' distances from the reference points) and the twist (psi
// against the reference frames' angle, rad; both in whichever atlas chart the plugin is in:
// rolling_test_util.h), at dt = 1/64, 1/128, 1/256 s; the measured order between consecutive steps
// is above 1.8.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "plugin/surfaces/surfaces.h"
#include "tests/kinematics/contact_motion_harness.h"
#include "tests/plugin/plugin_test_util.h"
#include "tests/plugin/rolling_test_util.h"

namespace biomorph {
namespace {

using test::Eta;

constexpr double kPi = 3.141592653589793238462643383279502884;

struct SurfaceSpec {
  std::string kind;
  std::vector<double> params;
};

struct LoopCase {
  std::string name;
  SurfaceSpec f, o;  // f on the driven body F, o on the world
  ContactCoordinates eta0;
  double omega = 1.0;  // rad/s
  // Bounds on the errors at dt = 1/256 s: the measured values (the same under every integrator,
  // which all land on the same sampled poses) with 1.5x headroom. Measured drift / twist:
  // sphere-plane 6.6e-8 m / 7.8e-6 rad, sphere-sphere 3.5e-9 / 1.9e-6, ellipsoid-plane 5.9e-8 /
  // 7.8e-6, crossed saddles 4.9e-12 / 2.9e-9; orders 2.00 (saddles' drift 2.2-2.5, near round-off).
  double max_drift = 0.0, max_twist = 0.0;
};

// gtest prints a parameter in test listings (and so in ctest's names): the case's name, not bytes.
void PrintTo(const LoopCase& c, std::ostream* os) { *os << c.name; }

std::vector<LoopCase> Loops() {
  const double inf = std::numeric_limits<double>::infinity();
  return {
      {"SpherePlane", {"sphere", {0.05}}, {"plane", {inf, inf}}, Eta(0.3, -0.2, 0.01, -0.02, 0.4), 1.0,
       1e-7, 1.2e-5},
      {"SphereSphere", {"sphere", {0.03}}, {"sphere", {0.05}}, Eta(0.2, 0.25, -0.4, -0.3, -0.7), 1.0,
       5.3e-9, 3e-6},
      {"EllipsoidPlane", {"ellipsoid", {0.05, 0.03}}, {"plane", {inf, inf}}, Eta(0.1, 0.3, 0.0, 0.0, 1.1), 1.0,
       9e-8, 1.2e-5},
      // Two saddles crossed at 90 degrees.
      {"SaddleSaddleCrossed", {"saddle", {0.01, 10.0, 0.02}}, {"saddle", {0.01, 10.0, 0.02}},
       Eta(0.1, 0.002, -0.2, -0.001, 0.5 * kPi), 0.4,
       7.5e-12, 4.4e-9},
  };
}

struct Integrator {
  const char* name;
  int value;
};

class RollingOrderTest : public ::testing::TestWithParam<LoopCase> {};

TEST_P(RollingOrderTest, ClosedLoopErrorsAreSecondOrderUnderEveryIntegrator) {
  const LoopCase& c = GetParam();
  const std::unique_ptr<Surface> surface_f = MakeSurface(c.f.kind, c.f.params);
  const std::unique_ptr<Surface> surface_o = MakeSurface(c.o.kind, c.o.params);
  test::ContactMotionCase mc;
  mc.surface_f = surface_f.get();
  mc.surface_o = surface_o.get();
  mc.eta0 = c.eta0;
  mc.options.motion = ContactMotion::kRolling;
  mc.X_W_So0.linear() = ExpSO3(Vec3(0.3, -0.5, 0.8));
  mc.X_W_So0.translation() = Vec3(0.1, -0.2, 0.05);
  const double omega = c.omega;
  mc.relative_twist = [omega](double t) {
    Vec6 V = Vec6::Zero();
    V(3) = omega * std::cos(2.0 * kPi * t);
    V(4) = omega * std::sin(2.0 * kPi * t);
    return V;
  };
  mc.duration = 1.0;
  constexpr int kReferenceSteps = 4096;
  std::vector<test::ContactMotionState> reference;
  ASSERT_TRUE(test::Simulate(mc, test::Integrator::kRk4, kReferenceSteps, &reference).ok) << c.name;
  const ContactCoordinates& eta_ref = reference.back().eta;

  const std::string path = test::WriteModel(
      "rolling_loop_" + c.name + ".xml",
      test::DrivenContactXml(c.f.kind, c.f.params, c.o.kind, c.o.params, mc.X_W_So0, reference.front().X_W_Sf, &c.eta0));
  ModelPtr model = LoadModel(path);
  mjModel* m = model.get();
  const Plant plant(m);

  const std::vector<Integrator> integrators = {{"Euler", mjINT_EULER},
                                               {"implicitfast", mjINT_IMPLICITFAST},
                                               {"implicit", mjINT_IMPLICIT},
                                               {"RK4", mjINT_RK4}};
  const std::vector<int> steps = {64, 128, 256};
  std::ostringstream table;
  table << std::scientific << std::setprecision(2);
  for (const Integrator& integrator : integrators) {
    std::vector<double> drift, twist;
    for (int n : steps) {
      m->opt.integrator = integrator.value;
      m->opt.timestep = 1.0 / n;
      DataPtr data = MakeData(m);
      mjData* d = data.get();
      const int stride = kReferenceSteps / n;
      bool clean = true;
      for (int i = 0; i < n; ++i) {
        test::DriveTo(m, d, reference[(i + 1) * stride].X_W_Sf);
        mj_step(m, d);
        if (plant.contact(d, 0).status() != ContactStatus::kOk) clean = false;
      }
      mj_forward(m, d);  // commits the coordinates at the final pose
      EXPECT_TRUE(clean && plant.contact(d, 0).status() == ContactStatus::kOk) << c.name << " " << integrator.name;
      // The body followed the samples (the springs' pull is negligible).
      const Vec3 p_end(d->qpos[0], d->qpos[1], d->qpos[2]);
      EXPECT_LT((p_end - reference.back().X_W_Sf.translation()).norm(), 1e-9) << c.name << " " << integrator.name;
      const test::AnchorError e =
          test::AnchorErrorOf(plant.contact(d, 0), reference.back().X_W_Sf.linear(), reference.back().X_W_So.linear(),
                              surface_f->Point(eta_ref.alpha_f), surface_o->Point(eta_ref.alpha_o));
      drift.push_back(e.drift);
      twist.push_back(e.twist);
    }
    table << "\n  " << integrator.name << ":";
    for (size_t i = 0; i < steps.size(); ++i) {
      table << " dt=1/" << steps[i] << " drift=" << drift[i] << " m twist=" << twist[i] << " rad;";
    }
    for (size_t i = 0; i + 1 < steps.size(); ++i) {
      table << " order " << std::setprecision(2) << std::fixed << std::log2(drift[i] / drift[i + 1]) << "/"
            << std::log2(twist[i] / twist[i + 1]) << std::scientific;
    }
    for (size_t i = 0; i + 1 < steps.size(); ++i) {
      EXPECT_GT(std::log2(drift[i] / drift[i + 1]), 1.8) << c.name << " " << integrator.name << " drift";
      EXPECT_GT(std::log2(twist[i] / twist[i + 1]), 1.8) << c.name << " " << integrator.name << " twist";
    }
    EXPECT_LT(drift.back(), c.max_drift) << c.name << " " << integrator.name;
    EXPECT_LT(twist.back(), c.max_twist) << c.name << " " << integrator.name;
  }
  std::printf("%s:%s\n", c.name.c_str(), table.str().c_str());
  RecordProperty("errors", table.str());
}

INSTANTIATE_TEST_SUITE_P(Pairs, RollingOrderTest, ::testing::ValuesIn(Loops()),
                         [](const ::testing::TestParamInfo<LoopCase>& info) { return info.param.name; });

}  // namespace
}  // namespace biomorph
