// The springs' stability per mode (plugin/README.md, "Integration"), tested at the edge.
//
// Each scene isolates one mode of one element; gravity off unless the mode needs a load (the
// tendon hangs a mass), every body on the joints that carry the mode only, so the mode is a
// single damped oscillator x'' + c x' + omega^2 x = 0 with omega^2 = k J M^-1 J^T and
// c = d J M^-1 J^T (J the element's row on the joints):
//   normal      a 30 g ball (R = 20 mm) on the floor, sliding along z:  omega^2 = mu_t / m
//   tangential  the ball sliding along x and turning about y:  omega^2 = mu_t (1/m + R^2/I),
//               I = 2/5 m R^2 (the contact point's tangential velocity is x' - R theta')
//   spin        the ball turning about z:  omega^2 = mu_r / I
//   tendon      a 100 g bob on a slide, hanging from a tendon preloaded by its weight:
//               omega^2 = k_t / m
// With integration=explicit MuJoCo's semi-implicit Euler takes the spring force and damping at
// the step's start: x_{n+1} - (2 - c h - (omega h)^2) x_n + (1 - c h) x_{n-1} = 0, whose roots lie
// in the unit circle iff c h < 2 and (omega h)^2 + 2 c h < 4 (Jury), so the edge is
// h* = (sqrt(c^2 + 4 omega^2) - c) / omega^2. Explicit: stable at 0.95 h*, unstable at 1.05 h*.
// integration=implicit (the velocity form, I.2 of plugin/physics/implicit_step.h) is that scheme
// with omega'^2 = omega^2 / (1 + c h + a), c' = c / (1 + c h + a), a = (omega h)^2: stable at any h;
// from rest at x0 its deflection stays within x0 / sqrt(1 - (omega' h)^2 / 4) (the level set of its
// invariant, damping only shrinks it) and decays at c' per unit time. integration=backward_euler
// (I.1): never beyond x0 (its energy never rises), gone within a few steps at omega h >= 20.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "plugin/mujoco/implicit_integration.h"
#include "tests/plugin/plugin_test_util.h"

namespace biomorph {
namespace {

constexpr double kMass = 0.03, kRadius = 0.02, kBob = 0.1;

using test::Num;

enum class Mode { kNormal, kTangential, kSpin, kTendon };

struct ModeCase {
  const char* name;
  Mode mode;
  double stiffness;  // mu_t (normal, tangential), mu_r (spin), k_t (tendon)
  double zeta;       // damping ratio of the mode
};

// gtest prints a parameter in test listings (and so in ctest's names): the mode's name, not bytes.
void PrintTo(const ModeCase& c, std::ostream* os) { *os << c.name; }

double Omega2PerStiffness(Mode mode) {
  const double inertia = 0.4 * kMass * kRadius * kRadius;
  switch (mode) {
    case Mode::kNormal: return 1.0 / kMass;
    case Mode::kTangential: return 1.0 / kMass + kRadius * kRadius / inertia;
    case Mode::kSpin: return 1.0 / inertia;
    case Mode::kTendon: return 1.0 / kBob;
  }
  return 0.0;
}

// The damping coefficient that gives the mode the damping ratio zeta: c = d w = 2 zeta omega.
double DampingFor(const ModeCase& c) {
  const double w = Omega2PerStiffness(c.mode);
  const double omega = std::sqrt(c.stiffness * w);
  return 2.0 * c.zeta * omega / w;
}

double ExplicitEdge(const ModeCase& c) {
  const double omega2 = c.stiffness * Omega2PerStiffness(c.mode);
  const double damping = 2.0 * c.zeta * std::sqrt(omega2);
  return (std::sqrt(damping * damping + 4.0 * omega2) - damping) / omega2;
}

std::string SceneXml(const ModeCase& c, double h, const std::string& integration) {
  const std::string d = Num(DampingFor(c));
  const std::string k = Num(c.stiffness);
  const std::string option = "<option timestep=\"" + Num(h) + "\" integrator=\"Euler\"" +
                             (c.mode == Mode::kTendon ? "" : " gravity=\"0 0 0\"") + "/>";
  if (c.mode == Mode::kTendon) {
    return "<mujoco model=\"tendon_mode\">" + option +
           "<worldbody><site name=\"anchor\" pos=\"0 0 0.2\"/>"
           "<body name=\"bob\" pos=\"0 0 0.1\"><joint name=\"z\" type=\"slide\" axis=\"0 0 1\"/>"
           "<geom type=\"sphere\" size=\"0.01\" mass=\"0.1\" contype=\"0\" conaffinity=\"0\"/>"
           "<site name=\"hook\" pos=\"0 0 0\"/></body></worldbody>"
           "<tendon><spatial name=\"cord\"><site site=\"anchor\"/><site site=\"hook\"/></spatial></tendon>"
           "<extension><plugin plugin=\"biomorph.tendon\"><instance name=\"cord\">"
           "<config key=\"stiffness\" value=\"" + k + "\"/><config key=\"damping\" value=\"" + d + "\"/>"
           "<config key=\"preload\" value=\"" + Num(kBob * 9.81) + "\"/>"
           "<config key=\"integration\" value=\"" + integration + "\"/>"
           "</instance></plugin></extension></mujoco>";
  }
  std::string joints;
  std::string stiffness = k + ",0", damping = d + ",0";
  switch (c.mode) {
    case Mode::kNormal: joints = "<joint name=\"z\" type=\"slide\" axis=\"0 0 1\"/>"; break;
    case Mode::kTangential:
      joints = "<joint name=\"x\" type=\"slide\" axis=\"1 0 0\"/><joint name=\"ry\" type=\"hinge\" axis=\"0 1 0\"/>";
      break;
    case Mode::kSpin:
      joints = "<joint name=\"rz\" type=\"hinge\" axis=\"0 0 1\"/>";
      stiffness = "1e4," + k;
      damping = "0," + d;
      break;
    default: break;
  }
  return "<mujoco model=\"contact_mode\">" + option +
         "<worldbody><geom name=\"floor\" type=\"plane\" size=\"1 1 0.01\" contype=\"0\" conaffinity=\"0\"/>"
         "<body name=\"ball\" pos=\"0 0 0.02\">" + joints +
         "<geom name=\"ball\" type=\"sphere\" size=\"0.02\" mass=\"0.03\" contype=\"0\" conaffinity=\"0\"/>"
         "</body></worldbody>"
         "<extension><plugin plugin=\"biomorph.contact\"><instance name=\"ball_floor\">"
         "<config key=\"geom1\" value=\"floor\"/><config key=\"geom2\" value=\"ball\"/>"
         "<config key=\"quat2\" value=\"0.5,-0.5,-0.5,-0.5\"/>"
         "<config key=\"stiffness\" value=\"" + stiffness + "\"/><config key=\"damping\" value=\"" + damping + "\"/>"
         "<config key=\"integration\" value=\"" + integration + "\"/>"
         "</instance></plugin></extension></mujoco>";
}

// The mode's coordinate in the element's own terms: the contact's deflection component (normal z,
// tangential x, spin), the bob's displacement from the equilibrium (qpos0).
double ModeCoordinate(Mode mode, const mjData* d, const Plant& plant) {
  switch (mode) {
    case Mode::kNormal: return plant.contact(d, 0).deflection()(2);
    case Mode::kTangential: return plant.contact(d, 0).deflection()(0);
    case Mode::kSpin: return plant.contact(d, 0).deflection()(5);
    case Mode::kTendon: return d->qpos[0];
  }
  return 0.0;
}

struct ModeRun {
  double initial = 0.0, peak = 0.0, final = 0.0;
  bool finite = true;
};

// Seats the contact at the relaxed pose, displaces the mode, steps `steps` times.
ModeRun Simulate(const ModeCase& c, double h, const std::string& integration, int steps) {
  const std::string path = test::WriteModel(std::string("implicit_mode_") + integration + ".xml", SceneXml(c, h, integration));
  ModelPtr model = LoadModel(path);
  DataPtr data = MakeData(model.get());
  mjModel* m = model.get();
  mjData* d = data.get();
  const Plant plant(m);
  mj_forward(m, d);  // seats the anchors at the relaxed pose
  // A small displacement: 10 um, 1 mrad (the scenes stay linear).
  d->qpos[0] = c.mode == Mode::kSpin ? 1e-3 : 1e-5;
  mj_forward(m, d);
  ModeRun run;
  run.initial = std::abs(ModeCoordinate(c.mode, d, plant));
  for (int i = 0; i < steps && run.finite; ++i) {
    mj_step(m, d);
    mj_forward(m, d);
    const double x = std::abs(ModeCoordinate(c.mode, d, plant));
    run.finite = std::isfinite(x) && x < 1.0;
    run.peak = std::max(run.peak, x);
    run.final = x;
  }
  return run;
}

class SpringModeEdge : public ::testing::TestWithParam<ModeCase> {};

TEST_P(SpringModeEdge, ExplicitIsStableJustBelowTheEdgeAndUnstableJustAbove) {
  const ModeCase c = GetParam();
  const double edge = ExplicitEdge(c);
  // 600 steps: at 0.95 h* the mode's roots have modulus sqrt(1 - c h) ~ 0.96 (zeta = 0.01..0.02),
  // so it decays below 1e-3 of its start; at 1.05 h* a root lies beyond -1.1 and it grows past
  // 1e3 times its start (or leaves the scene).
  const ModeRun below = Simulate(c, 0.95 * edge, "explicit", 600);
  EXPECT_TRUE(below.finite) << c.name;
  EXPECT_LT(below.final, 1e-3 * below.initial) << c.name << " at 0.95 h* = " << 0.95 * edge;
  const ModeRun above = Simulate(c, 1.05 * edge, "explicit", 600);
  EXPECT_TRUE(!above.finite || above.peak > 1e3 * above.initial) << c.name << " at 1.05 h* = " << 1.05 * edge;
}

TEST_P(SpringModeEdge, ImplicitIsStableAndSettlesAtTenAndAHundredTimesTheEdge) {
  const ModeCase c = GetParam();
  const double omega2 = c.stiffness * Omega2PerStiffness(c.mode), damping = 2.0 * c.zeta * std::sqrt(omega2);
  for (double factor : {10.0, 100.0}) {
    const double h = factor * ExplicitEdge(c), a = omega2 * h * h;
    const double omega2_h2 = a / (1.0 + damping * h + a), damping_h = damping * h / (1.0 + damping * h + a);
    // The map's determinant is 1 - c' h: its amplitude falls at least by e^(-c' h / 2) per step;
    // enough steps for 1 / 1.5e3, times the level set's 1 / sqrt(1 - 1/4) at most: below 1e-3.
    const int steps = static_cast<int>(2.0 * std::log(1.5e3) / damping_h) + 1;
    const ModeRun run = Simulate(c, h, "implicit", steps);
    ASSERT_TRUE(run.finite) << c.name << " at " << factor << " h*";
    // 1e-9 relative for round-off and the anchors' second-order geometry.
    EXPECT_LE(run.peak, run.initial / std::sqrt(1.0 - omega2_h2 / 4.0) * (1.0 + 1e-9))
        << c.name << " at " << factor << " h*";
    EXPECT_LT(run.final, 1e-3 * run.initial) << c.name << " at " << factor << " h* after " << steps << " steps";
  }
}

TEST_P(SpringModeEdge, BackwardEulerIsStableAndSettlesAtTenAndAHundredTimesTheEdge) {
  const ModeCase c = GetParam();
  for (double factor : {10.0, 100.0}) {
    const ModeRun run = Simulate(c, factor * ExplicitEdge(c), "backward_euler", 60);
    ASSERT_TRUE(run.finite) << c.name << " at " << factor << " h*";
    // Backward Euler's energy never rises and the start is at rest: the deflection stays within
    // its start (1e-9 relative for round-off and the anchors' second-order geometry).
    EXPECT_LE(run.peak, run.initial * (1.0 + 1e-9)) << c.name << " at " << factor << " h*";
    // omega h >= 20: each step keeps at most 1/20 of the energy-norm, so 60 steps settle.
    EXPECT_LT(run.final, 1e-6 * run.initial) << c.name << " at " << factor << " h*";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Modes, SpringModeEdge,
    ::testing::Values(ModeCase{"normal", Mode::kNormal, 1e6, 0.02}, ModeCase{"tangential", Mode::kTangential, 1e6, 0.02},
                      ModeCase{"spin", Mode::kSpin, 0.1, 0.02}, ModeCase{"tendon", Mode::kTendon, 1e4, 0.02}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(ImplicitEnergy, BackwardEulerTakesExactlyItsFactorOfAnUndampedModesEnergyPerStep) {
  // Backward Euler on x'' = -omega^2 x maps (omega x, v) by a rotation scaled by
  // 1 / sqrt(1 + (omega h)^2): the energy 1/2 m v^2 + 1/2 k x^2 falls by 1 / (1 + (omega h)^2)
  // per step, for any phase.
  for (double omega_h : {0.1, 1.0, 2.0, 20.0}) {
    const ModeCase c{"normal", Mode::kNormal, 1e6, 0.0};
    const double omega = std::sqrt(c.stiffness / kMass);
    const std::string path = test::WriteModel("implicit_energy.xml", SceneXml(c, omega_h / omega, "backward_euler"));
    ModelPtr model = LoadModel(path);
    DataPtr data = MakeData(model.get());
    mjModel* m = model.get();
    mjData* d = data.get();
    mj_forward(m, d);
    d->qpos[0] = 1e-3;  // the floor is flat and the anchor at the ball's bottom: linear at any size
    auto energy = [&] { return 0.5 * kMass * d->qvel[0] * d->qvel[0] + 0.5 * c.stiffness * d->qpos[0] * d->qpos[0]; };
    const double expected = 1.0 / (1.0 + omega_h * omega_h);
    double worst = 0.0;
    const double start = energy();
    // While the energy is above 1e-8 of its start (the slide above 1e-7 m: its round-off, 4e-18 m
    // at z = 0.02 m, stays below 1e-10 of it).
    for (int i = 0; i < 200 && energy() > 1e-8 * start; ++i) {
      const double before = energy();
      mj_step(m, d);
      worst = std::max(worst, std::abs(energy() / before / expected - 1.0));
    }
    // The contact's deflection is the slide exactly, so the step is linear: round-off.
    EXPECT_LT(worst, 1e-9) << "omega h = " << omega_h;  // measured 2.8e-10 (omega h = 20)
    std::printf("omega h = %g: worst relative deviation of the energy ratio %.3g\n", omega_h, worst);
  }
}

TEST(ImplicitEnergy, TheVelocityFormKeepsItsInvariantOfAnUndampedMode) {
  // (I.2) on x'' = -omega^2 x is semi-implicit Euler with k' = k / (1 + (omega h)^2), which
  // conserves m v^2 + k' x^2 - h k' x v exactly: no numerical dissipation, at any omega h.
  for (double omega_h : {0.1, 1.0, 2.0, 20.0}) {
    const ModeCase c{"normal", Mode::kNormal, 1e6, 0.0};
    const double omega = std::sqrt(c.stiffness / kMass), h = omega_h / omega;
    const double k = c.stiffness / (1.0 + omega_h * omega_h);
    const std::string path = test::WriteModel("implicit_invariant.xml", SceneXml(c, h, "implicit"));
    ModelPtr model = LoadModel(path);
    DataPtr data = MakeData(model.get());
    mjModel* m = model.get();
    mjData* d = data.get();
    mj_forward(m, d);
    d->qpos[0] = 1e-3;  // linear at any size (flat floor)
    auto invariant = [&] {
      const double x = d->qpos[0], v = d->qvel[0];
      return kMass * v * v + k * x * x - h * k * x * v;
    };
    const double start = invariant();
    double worst = 0.0;
    for (int i = 0; i < 200; ++i) {
      mj_step(m, d);
      worst = std::max(worst, std::abs(invariant() / start - 1.0));
    }
    EXPECT_LT(worst, 1e-9) << "omega h = " << omega_h;
    std::printf("omega h = %g: worst relative drift of the invariant %.3g\n", omega_h, worst);
  }
}

// One setting governs the model: a value the instances disagree on, or an unknown one, is a load
// error naming the instance, the key and the value; one instance's value governs the others.
TEST(IntegrationSetting, ConflictsAndUnknownValuesAreLoadErrors) {
  const std::string hand = test::ReadFile(test::ModelPath("hand3.xml"));
  auto with = [&](const std::string& instance, const std::string& value, std::string xml) {
    const std::string open = "<instance name=\"" + instance + "\">";
    const size_t at = xml.find(open);
    EXPECT_NE(at, std::string::npos) << instance;
    return xml.insert(at + open.size(), "<config key=\"integration\" value=\"" + value + "\"/>");
  };
  const struct {
    const char* sentence;
    std::string xml;
    std::string message;  // empty: loads
  } cases[] = {
      {"two instances that disagree", with("f2_tip", "explicit", with("f1_mcp", "backward_euler", hand)),
       "biomorph.contact \"f2_tip\": integration: \"explicit\" conflicts with biomorph.contact \"f1_mcp\"'s "
       "\"backward_euler\""},
      {"a contact and a tendon that disagree",
       with("f1_mcp_palmar", "implicit", with("f1_tip", "explicit", hand)),
       "biomorph.tendon \"f1_mcp_palmar\": integration: \"implicit\" conflicts with biomorph.contact \"f1_tip\"'s"},
      {"an unknown value", with("f1_pip", "semi", hand),
       "biomorph.contact \"f1_pip\": integration: \"semi\" must be implicit, backward_euler or explicit"},
      {"two instances that agree", with("f2_tip", "explicit", with("f1_mcp", "explicit", hand)), ""},
  };
  for (const auto& c : cases) {
    const std::string path = test::WriteModel("integration_setting.xml", c.xml);
    if (c.message.empty()) {
      EXPECT_NO_THROW(LoadModel(path)) << c.sentence;
      continue;
    }
    try {
      LoadModel(path);
      ADD_FAILURE() << c.sentence << ": loaded";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << c.sentence << ": " << e.what();
    }
  }
}

TEST(IntegrationSetting, OneInstanceGovernsTheModel) {
  const std::string hand = test::ReadFile(test::ModelPath("hand3.xml"));
  const struct {
    const char* value;
    bool has_system;
  } cases[] = {{"", true}, {"implicit", true}, {"backward_euler", true}, {"explicit", false}};
  for (const auto& c : cases) {
    std::string xml = hand;
    if (*c.value) {
      const std::string open = "<instance name=\"f3_dip\">";
      xml.insert(xml.find(open) + open.size(), std::string("<config key=\"integration\" value=\"") + c.value + "\"/>");
    }
    ModelPtr model = LoadModel(test::WriteModel("integration_governs.xml", xml));
    DataPtr d = MakeData(model.get());
    const ImplicitIntegrator* integrator = FindImplicitIntegrator(model.get(), d.get());
    EXPECT_EQ(integrator != nullptr, c.has_system) << "integration=" << c.value;
    if (integrator) {
      // Every movable body of the hand (9 bones and the ball) is one block of 6.
      EXPECT_EQ(integrator->system().blocks(), 10) << c.value;
      EXPECT_EQ(integrator->system().dofs(), 60) << c.value;
      EXPECT_EQ(integrator->system().fill_blocks(), 0) << c.value;
    }
  }
}

// The system lives in the owner's plugin data per mjData: a copy made between mj_step1 (the latch)
// and mj_step2 (the correction) finishes the step bitwise like the original, and the correction
// did act (the explicit hand's step differs).
TEST(ImplicitCopy, ACopyBetweenStep1AndStep2FinishesTheStepLikeTheOriginal) {
  ModelPtr model = LoadModel(test::ModelPath("hand3.xml"));
  const mjModel* m = model.get();
  DataPtr d = MakeData(m), copy = MakeData(m);
  for (int i = 0; i < 20; ++i) {
    for (int a = 0; a < m->nu; ++a) d->ctrl[a] = 1e-3 * std::sin(0.3 * i + a);
    mj_step(m, d.get());
  }
  mj_step1(m, d.get());
  mj_copyData(copy.get(), m, d.get());
  mj_step2(m, d.get());
  mj_step2(m, copy.get());
  for (int i = 0; i < m->nq; ++i) EXPECT_EQ(copy->qpos[i], d->qpos[i]) << "qpos " << i;
  for (int i = 0; i < m->nv; ++i) EXPECT_EQ(copy->qvel[i], d->qvel[i]) << "qvel " << i;
  // The same step with integration=explicit from the same state: the correction moved the
  // velocities.
  std::string xml = test::ReadFile(test::ModelPath("hand3.xml"));
  const std::string open = "<instance name=\"f1_tip\">";
  xml.insert(xml.find(open) + open.size(), "<config key=\"integration\" value=\"explicit\"/>");
  ModelPtr explicit_model = LoadModel(test::WriteModel("hand_explicit_copy.xml", xml));
  const mjModel* me = explicit_model.get();
  DataPtr e = MakeData(me), again = MakeData(m);
  std::vector<mjtNum> state(mj_stateSize(m, mjSTATE_INTEGRATION));
  mj_getState(m, d.get(), state.data(), mjSTATE_INTEGRATION);
  mj_setState(me, e.get(), state.data(), mjSTATE_INTEGRATION);
  mj_setState(m, again.get(), state.data(), mjSTATE_INTEGRATION);
  mj_step(me, e.get());
  mj_step(m, again.get());
  double changed = 0.0;
  for (int i = 0; i < m->nv; ++i) changed = std::max(changed, std::abs(e->qvel[i] - again->qvel[i]));
  EXPECT_GT(changed, 1e-9) << "largest velocity change by the correction (m/s, rad/s)";
}

}  // namespace
}  // namespace biomorph
