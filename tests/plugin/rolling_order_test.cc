// The contact plugin's coordinates follow a rolling loop to second order in the time step, under
// every MuJoCo integrator (contact_plugin.h: the pose-driven advance). MuJoCo in the loop: body F
// (free, 1e6 kg, spherical inertia, no gravity, soft springs: the spring's pull moves it by less
// than 1e-12 m) is driven through the exact rolling motion of tests/kinematics' harness (its RK4
// at 4096 steps, contact violation ~1e-13), by setting before each step the qvel that carries
// MuJoCo's free joint from its present pose to the next sampled one. The rolling loop: the
// relative angular velocity turns once around the contact normal in 1 s,
//   w(t) = omega (cos 2 pi t, sin 2 pi t, 0) in C_f.
// After the loop the plugin's anchors are compared with the reference's: the contact-point drift
// (m, the larger of |c_f(alpha_f) - c_f(alpha_f_ref)| and the same on o) and the twist (psi error,
// rad), at dt = 1/64, 1/128, 1/256 s; the measured order between consecutive steps is above 1.8.
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/geometry/se3.h"
#include "plugin/surfaces/surfaces.h"
#include "tests/kinematics/contact_motion_harness.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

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

std::string Numbers(const std::vector<double>& values) {
  std::ostringstream s;
  s.precision(17);
  for (size_t i = 0; i < values.size(); ++i) s << (i ? "," : "") << values[i];
  return s.str();
}

std::string Spaced(const std::vector<double>& values) {
  std::string text = Numbers(values);
  std::replace(text.begin(), text.end(), ',', ' ');
  return text;
}

std::vector<double> PoseNumbers(const RigidTransform& X, bool quaternion_only) {
  const Eigen::Quaterniond q(X.linear());
  if (quaternion_only) return {q.w(), q.x(), q.y(), q.z()};
  return {X.translation().x(), X.translation().y(), X.translation().z()};
}

std::string Params(const SurfaceSpec& s) {
  std::ostringstream out;
  out.precision(17);
  for (size_t i = 0; i < s.params.size(); ++i) {
    out << (i ? "," : "");
    if (std::isinf(s.params[i])) {
      out << "inf";
    } else {
      out << s.params[i];
    }
  }
  return out.str();
}

std::string LoopModel(const LoopCase& c, const RigidTransform& X_W_So, const RigidTransform& X_W_Sf0) {
  std::ostringstream xml;
  xml << "<mujoco model=\"rolling_loop\"><option gravity=\"0 0 0\" timestep=\"0.01\"/>"
      << "<extension><plugin plugin=\"biomorph.contact\"><instance name=\"loop\">"
      << "<config key=\"geom1\" value=\"f\"/><config key=\"geom2\" value=\"o\"/>"
      << "<config key=\"surface1\" value=\"" << c.f.kind << "\"/><config key=\"params1\" value=\"" << Params(c.f)
      << "\"/><config key=\"surface2\" value=\"" << c.o.kind << "\"/><config key=\"params2\" value=\""
      << Params(c.o) << "\"/>"
      << "<config key=\"quat1\" value=\"1,0,0,0\"/><config key=\"quat2\" value=\"1,0,0,0\"/>"
      << "<config key=\"alpha1\" value=\"" << Numbers({c.eta0.alpha_f.x(), c.eta0.alpha_f.y()}) << "\"/>"
      << "<config key=\"alpha2\" value=\"" << Numbers({c.eta0.alpha_o.x(), c.eta0.alpha_o.y()}) << "\"/>"
      << "<config key=\"psi\" value=\"" << Numbers({c.eta0.psi}) << "\"/>"
      << "<config key=\"stiffness\" value=\"10,0.01\"/>"
      << "</instance></plugin></extension><worldbody>"
      << "<geom name=\"o\" type=\"sphere\" size=\"0.01\" contype=\"0\" conaffinity=\"0\" pos=\""
      << Spaced(PoseNumbers(X_W_So, false)) << "\" quat=\"" << Spaced(PoseNumbers(X_W_So, true)) << "\"/>"
      << "<body name=\"F\" pos=\"" << Spaced(PoseNumbers(X_W_Sf0, false)) << "\" quat=\""
      << Spaced(PoseNumbers(X_W_Sf0, true)) << "\"><freejoint/>"
      << "<inertial pos=\"0 0 0\" mass=\"1e6\" diaginertia=\"1e3 1e3 1e3\"/>"
      << "<geom name=\"f\" type=\"sphere\" size=\"0.01\" contype=\"0\" conaffinity=\"0\"/>"
      << "</body></worldbody></mujoco>";
  return xml.str();
}

ContactCoordinates Eta(double uf, double vf, double uo, double vo, double psi) {
  ContactCoordinates eta;
  eta.alpha_f = Vec2(uf, vf);
  eta.alpha_o = Vec2(uo, vo);
  eta.psi = psi;
  return eta;
}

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

  const std::string path = test::WriteModel("rolling_loop_" + c.name + ".xml",
                                            LoopModel(c, mc.X_W_So0, reference.front().X_W_Sf));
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
        // The qvel that carries the free joint from its present pose to the next sample.
        const RigidTransform& next = reference[(i + 1) * stride].X_W_Sf;
        const Vec3 p(d->qpos[0], d->qpos[1], d->qpos[2]);
        const Mat3 R = Eigen::Quaterniond(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]).normalized().toRotationMatrix();
        const Vec3 v = (next.translation() - p) / m->opt.timestep;
        const Vec3 w = LogSO3(R.transpose() * next.linear()) / m->opt.timestep;  // body frame
        for (int k = 0; k < 3; ++k) {
          d->qvel[k] = v(k);
          d->qvel[3 + k] = w(k);
        }
        mj_step(m, d);
        if (plant.contact(d, 0).status() != ContactStatus::kOk) clean = false;
      }
      mj_forward(m, d);  // commits the coordinates at the final pose
      EXPECT_TRUE(clean && plant.contact(d, 0).status() == ContactStatus::kOk) << c.name << " " << integrator.name;
      // The body followed the samples (the springs' pull is negligible).
      const Vec3 p_end(d->qpos[0], d->qpos[1], d->qpos[2]);
      EXPECT_LT((p_end - reference.back().X_W_Sf.translation()).norm(), 1e-9) << c.name << " " << integrator.name;
      const ContactCoordinates eta = plant.contact(d, 0).coordinates();
      drift.push_back(std::max((surface_f->Point(eta.alpha_f) - surface_f->Point(eta_ref.alpha_f)).norm(),
                               (surface_o->Point(eta.alpha_o) - surface_o->Point(eta_ref.alpha_o)).norm()));
      twist.push_back(std::abs(std::remainder(eta.psi - eta_ref.psi, 2.0 * kPi)));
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
    if (c.max_drift > 0.0) EXPECT_LT(drift.back(), c.max_drift) << c.name << " " << integrator.name;
    if (c.max_twist > 0.0) EXPECT_LT(twist.back(), c.max_twist) << c.name << " " << integrator.name;
  }
  std::printf("%s:%s\n", c.name.c_str(), table.str().c_str());
  RecordProperty("errors", table.str());
}

INSTANTIATE_TEST_SUITE_P(Pairs, RollingOrderTest, ::testing::ValuesIn(Loops()),
                         [](const ::testing::TestParamInfo<LoopCase>& info) { return info.param.name; });

}  // namespace
}  // namespace biomorph
